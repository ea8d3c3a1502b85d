// thetad/reference/pid.hpp -- the gain-scheduled PID attitude baseline (docs/design.md §8).
//
// Per-axis PID on the Euler tracking error e (rad) and the body rate omega (rad/s):
//   u_i = -( Kp_i(s) e_i + Ki_i(s) integral(e_i) dt + Kd_i(s) omega_i ),   i = roll, pitch, yaw
// with every gain tabulated at breakpoints of a scheduling variable s (the X-33
// baseline schedules on flight condition; ours uses relative velocity) and
// interpolated linearly between them, clamped outside the table -- the structure
// of the conventional table-look-up ascent autopilot the paper compares against.
// The integral is forward-Euler at the controller period and clamped to
// +-integrator_limit (anti-windup).
//
// The gains themselves are data (data/pid/, with the procedure that designed
// them); this class only evaluates the schedule. Table size: value_count().
//
// Online path (control): noexcept, no heap allocation (the table is stored at
// construction), non-finite input -> PidStatus::NonFiniteInput with u = 0 and
// the integrator untouched.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <vector>

namespace thetad::reference {

/// Per-axis gain schedule. Axis order roll, pitch, yaw.
struct PidGainTable {
  std::vector<double> breakpoints;                 ///< scheduling variable, strictly increasing, >= 1 entry
  std::array<std::vector<double>, 3> kp;           ///< N m / rad, one per breakpoint
  std::array<std::vector<double>, 3> ki;           ///< N m / (rad s)
  std::array<std::vector<double>, 3> kd;           ///< N m s / rad

  /// @throws std::invalid_argument naming the field: empty or non-increasing or
  ///   non-finite breakpoints; a gain vector whose size differs from breakpoints;
  ///   a non-finite or negative gain.
  void validate() const;
  /// Number of table values the schedule needs: breakpoints + 9 gains per breakpoint.
  [[nodiscard]] std::size_t value_count() const noexcept;
};

struct PidSettings {
  double dt = 0.02;                 ///< controller period, s (> 0)
  double integrator_limit = 0.5;    ///< |integral(e)| bound per axis, rad s (> 0)
  /// @throws std::invalid_argument naming the field.
  void validate() const;
};

enum class PidStatus { Ok, NonFiniteInput };

/// Interpolated gains at one value of the scheduling variable.
struct PidGains {
  Eigen::Vector3d kp = Eigen::Vector3d::Zero();
  Eigen::Vector3d ki = Eigen::Vector3d::Zero();
  Eigen::Vector3d kd = Eigen::Vector3d::Zero();
};

class GainScheduledPid {
 public:
  /// @throws std::invalid_argument from table.validate() / settings.validate().
  GainScheduledPid(PidGainTable table, PidSettings settings);

  /// One control cycle: updates the integral with e*dt, then u from the gains at s.
  [[nodiscard]] PidStatus control(const Eigen::Vector3d& error, const Eigen::Vector3d& rate, double schedule,
                                  Eigen::Vector3d& u) noexcept;
  /// Gains at s (linear interpolation, clamped at the table ends). noexcept.
  [[nodiscard]] PidGains gains_at(double schedule) const noexcept;
  /// Clears the integral.
  void reset() noexcept { integral_.setZero(); }
  [[nodiscard]] const Eigen::Vector3d& integral() const noexcept { return integral_; }
  [[nodiscard]] const PidGainTable& table() const noexcept { return table_; }
  [[nodiscard]] const PidSettings& settings() const noexcept { return settings_; }

 private:
  PidGainTable table_;
  PidSettings settings_;
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();
};

}  // namespace thetad::reference
