// The synthetic X-33-class vehicle of data/vehicle/x33_synthetic.toml (SI units).
//
// Tables are keyed by the burn progress tau (seconds of full-throttle burn); the
// truth model advances tau at the current throttle, so a thrust loss stretches
// the trajectory in time (power-pack-out: ~200 s -> ~270 s to cutoff).
// Lookups are linear interpolation, clamped at the ends, allocation-free.
#pragma once

#include "thetad/verify/simulation.hpp"

#include <Eigen/Dense>

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace thetad::verify {

/// Piecewise-linear table y_j(x) with strictly increasing x. Lookup is
/// O(log n), noexcept, allocation-free; clamped outside [x_0, x_{n-1}].
class Table {
 public:
  Table() = default;
  /// Throws std::invalid_argument unless x is strictly increasing and every
  /// column has x.size() entries (at least 2).
  Table(std::vector<double> x, std::vector<std::vector<double>> columns);
  [[nodiscard]] double operator()(int column, double x) const noexcept;
  /// d y_column / dx of the segment containing x (0 outside the table).
  [[nodiscard]] double slope(int column, double x) const noexcept;
  [[nodiscard]] double x_front() const noexcept { return x_.front(); }
  [[nodiscard]] double x_back() const noexcept { return x_.back(); }
  [[nodiscard]] std::size_t size() const noexcept { return x_.size(); }
  [[nodiscard]] const std::vector<double>& x() const noexcept { return x_; }
  [[nodiscard]] const std::vector<double>& column(int c) const noexcept { return cols_[static_cast<std::size_t>(c)]; }

 private:
  [[nodiscard]] std::size_t segment(double x) const noexcept;
  std::vector<double> x_;
  std::vector<std::vector<double>> cols_;
};

/// Column indices of Vehicle::trajectory (keyed by tau).
enum TrajectoryColumn : int {
  kTNominal = 0, kAltitude, kVelocity, kMach, kQbar, kThrustFull, kMass, kIxx, kIyy, kIzz, kIxz, kThrustZOffset,
  kNumTrajectoryColumns
};
/// Column indices of Vehicle::guidance (keyed by relative velocity) -- degrees.
enum GuidanceColumn : int { kRollCmd = 0, kPitchCmd, kYawCmd };

struct EffectorData {
  std::string name;
  bool engine = false;
  double min = 0, max = 0;      ///< rad (surfaces) or throttle fraction (engines)
  double rate = 0;              ///< rad/s or 1/s
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  ///< surfaces: torque per (qbar*rad) [m^3];
                                                     ///< engines: r x direction [m]
};

struct Vehicle {
  std::string name;
  double tau_meco_s = 0;
  double thrust_reduction_time_s = 0;
  double thrust_reduction_ramp_s = 0;
  double thrust_reduction_throttle = 1;
  double engine_lag_s = 0;
  double surface_lag_s = 0;
  double pitch_per_alpha_m3 = 0, yaw_per_beta_m3 = 0, roll_per_beta_m3 = 0;
  Table trajectory;  ///< keyed by tau
  Table guidance;    ///< keyed by relative velocity
  std::array<EffectorData, kNumEffectors> effectors;
  double max_q_time_s = 0;  ///< nominal time of max dynamic pressure (derived)

  /// Inertia tensor at burn progress tau (kg m^2), Ixz product as in I = [Ixx 0 -Ixz; 0 Iyy 0; -Ixz 0 Izz].
  [[nodiscard]] Eigen::Matrix3d inertia(double tau) const noexcept;
  /// d inertia / d tau.
  [[nodiscard]] Eigen::Matrix3d inertia_slope(double tau) const noexcept;
};

/// Default vehicle file: <data>/vehicle/x33_synthetic.toml.
[[nodiscard]] std::filesystem::path default_vehicle_file();
/// Loads and validates a vehicle file; throws InputError (file:line:col).
[[nodiscard]] Vehicle load_vehicle(const std::filesystem::path& file = default_vehicle_file());

}  // namespace thetad::verify
