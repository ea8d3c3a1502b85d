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
#include <memory>
#include <string>
#include <vector>

namespace thetad::verify {

/// Piecewise-linear table y_j(x) with strictly increasing x. Lookup is
/// O(log n), noexcept, allocation-free; clamped outside [x_0, x_{n-1}].
///
/// For many columns at one x, or a slowly moving x (the simulation's 200 Hz steps),
/// locate() finds the segment once, starting from a hint (the previous Point: O(1)
/// when x moved by less than one segment), and at()/slope_at() interpolate any
/// column there. They return exactly what operator()/slope() return for that x.
class Table {
 public:
  /// Where x falls: segment i (x_i <= x < x_{i+1}) and fraction f in it; `side` is
  /// -1 at or below x_0, +1 at or above x_{n-1} (clamped), 0 inside.
  struct Point {
    std::size_t i = 0;
    double f = 0.0;
    int side = -1;
  };
  Table() = default;
  /// Throws std::invalid_argument unless x is strictly increasing and every
  /// column has x.size() entries (at least 2).
  Table(std::vector<double> x, std::vector<std::vector<double>> columns);
  [[nodiscard]] double operator()(int column, double x) const noexcept;
  /// d y_column / dx of the segment containing x (0 outside the table).
  [[nodiscard]] double slope(int column, double x) const noexcept;
  /// The Point of x; `hint` (a previous Point) only speeds up the search.
  [[nodiscard]] Point locate(double x, const Point& hint) const noexcept;
  [[nodiscard]] Point locate(double x) const noexcept;
  /// Column value at p: equals operator()(column, x) for the x p was located at.
  [[nodiscard]] double at(int column, const Point& p) const noexcept {
    const auto& c = cols_[static_cast<std::size_t>(column)];
    if (p.side < 0) return c.front();
    if (p.side > 0) return c.back();
    return c[p.i] + p.f * (c[p.i + 1] - c[p.i]);
  }
  /// Segment slope at p: equals slope(column, x).
  [[nodiscard]] double slope_at(int column, const Point& p) const noexcept {
    if (p.side != 0) return 0.0;
    return slopes_[static_cast<std::size_t>(column)][p.i];
  }
  [[nodiscard]] double x_front() const noexcept { return x_.front(); }
  [[nodiscard]] double x_back() const noexcept { return x_.back(); }
  [[nodiscard]] std::size_t size() const noexcept { return x_.size(); }
  [[nodiscard]] const std::vector<double>& x() const noexcept { return x_; }
  [[nodiscard]] const std::vector<double>& column(int c) const noexcept { return cols_[static_cast<std::size_t>(c)]; }

 private:
  [[nodiscard]] std::size_t segment(double x) const noexcept;
  std::vector<double> x_;
  std::vector<std::vector<double>> cols_;
  std::vector<std::vector<double>> slopes_;  // per column, per segment: (c[i+1] - c[i]) / (x[i+1] - x[i])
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
  /// The 6-DOF truth's data (<stem>_6dof.toml beside the file, vehicle_6dof.hpp); null if absent.
  std::shared_ptr<const struct SixDofVehicle> six_dof;

  /// Inertia tensor at burn progress tau (kg m^2), Ixz product as in I = [Ixx 0 -Ixz; 0 Iyy 0; -Ixz 0 Izz].
  [[nodiscard]] Eigen::Matrix3d inertia(double tau) const noexcept;
  /// d inertia / d tau.
  [[nodiscard]] Eigen::Matrix3d inertia_slope(double tau) const noexcept;
  /// The same at a located point of the trajectory table (no search).
  [[nodiscard]] Eigen::Matrix3d inertia(const Table::Point& p) const noexcept;
  [[nodiscard]] Eigen::Matrix3d inertia_slope(const Table::Point& p) const noexcept;
  /// The dispersed truth inertia at p: Ixx, Iyy, Izz, Ixz of inertia(p) scaled by
  /// s = (sxx, syy, szz, sxz) (DispersionDraw::inertia_scale), built in place (both truth
  /// models call it twice per integration step, §6).
  [[nodiscard]] Eigen::Matrix3d inertia(const Table::Point& p, const Eigen::Vector4d& s) const noexcept;
  /// Its rate: inertia_slope(p) scaled by s, times `dtau_dt` (d tau / dt over the step).
  [[nodiscard]] Eigen::Matrix3d inertia_rate(const Table::Point& p, const Eigen::Vector4d& s, double dtau_dt) const noexcept;
};

/// Default vehicle file: <data>/vehicle/x33_synthetic.toml.
[[nodiscard]] std::filesystem::path default_vehicle_file();
/// Loads and validates a vehicle file; throws InputError (file:line:col), among others when
/// the trajectory table's last tau_s is below tau_meco_s beyond its printed rounding (the
/// truths would read the table clamped at that row up to cutoff; data/vehicle/README.md).
[[nodiscard]] Vehicle load_vehicle(const std::filesystem::path& file = default_vehicle_file());

}  // namespace thetad::verify
