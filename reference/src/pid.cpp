#include "thetad/reference/pid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace thetad::reference {

namespace {
[[noreturn]] void invalid(const std::string& what) { throw std::invalid_argument(what); }

void check_gains(const std::array<std::vector<double>, 3>& g, const char* name, std::size_t n) {
  static const char* axis[3] = {"roll", "pitch", "yaw"};
  for (int i = 0; i < 3; ++i) {
    const auto& v = g[static_cast<std::size_t>(i)];
    if (v.size() != n) {
      invalid(std::string("PidGainTable.") + name + "[" + axis[i] + "] must have " + std::to_string(n) +
              " entries (one per breakpoint), got " + std::to_string(v.size()));
    }
    for (double x : v) {
      if (!(std::isfinite(x) && x >= 0.0)) {
        invalid(std::string("PidGainTable.") + name + "[" + axis[i] + "] entries must be finite and >= 0");
      }
    }
  }
}
}  // namespace

void PidGainTable::validate() const {
  if (breakpoints.empty()) invalid("PidGainTable.breakpoints must not be empty");
  for (std::size_t i = 0; i < breakpoints.size(); ++i) {
    if (!std::isfinite(breakpoints[i])) invalid("PidGainTable.breakpoints must be finite");
    if (i > 0 && !(breakpoints[i] > breakpoints[i - 1])) {
      invalid("PidGainTable.breakpoints must be strictly increasing (entry " + std::to_string(i) + ")");
    }
  }
  check_gains(kp, "kp", breakpoints.size());
  check_gains(ki, "ki", breakpoints.size());
  check_gains(kd, "kd", breakpoints.size());
}

std::size_t PidGainTable::value_count() const noexcept { return breakpoints.size() * 10; }

void PidSettings::validate() const {
  if (!(std::isfinite(dt) && dt > 0.0)) invalid("PidSettings.dt must be finite and > 0");
  if (!(std::isfinite(integrator_limit) && integrator_limit > 0.0)) {
    invalid("PidSettings.integrator_limit must be finite and > 0");
  }
}

GainScheduledPid::GainScheduledPid(PidGainTable table, PidSettings settings)
    : table_(std::move(table)), settings_(settings) {
  table_.validate();
  settings_.validate();
}

PidGains GainScheduledPid::gains_at(double s) const noexcept {
  const auto& x = table_.breakpoints;
  std::size_t i0 = 0, i1 = 0;
  double f = 0.0;
  if (x.size() > 1 && s > x.front()) {
    if (s >= x.back()) {
      i0 = i1 = x.size() - 1;
    } else {
      const auto it = std::upper_bound(x.begin(), x.end(), s);
      i1 = static_cast<std::size_t>(it - x.begin());
      i0 = i1 - 1;
      f = (s - x[i0]) / (x[i1] - x[i0]);
    }
  }
  PidGains g;
  for (int a = 0; a < 3; ++a) {
    const auto k = static_cast<std::size_t>(a);
    g.kp[a] = table_.kp[k][i0] + f * (table_.kp[k][i1] - table_.kp[k][i0]);
    g.ki[a] = table_.ki[k][i0] + f * (table_.ki[k][i1] - table_.ki[k][i0]);
    g.kd[a] = table_.kd[k][i0] + f * (table_.kd[k][i1] - table_.kd[k][i0]);
  }
  return g;
}

PidStatus GainScheduledPid::control(const Eigen::Vector3d& error, const Eigen::Vector3d& rate, double schedule,
                                    Eigen::Vector3d& u) noexcept {
  if (!error.allFinite() || !rate.allFinite() || !std::isfinite(schedule)) {
    u.setZero();
    return PidStatus::NonFiniteInput;
  }
  const double lim = settings_.integrator_limit;
  integral_ = (integral_ + settings_.dt * error).cwiseMax(-lim).cwiseMin(lim);
  const PidGains g = gains_at(schedule);
  u = -(g.kp.cwiseProduct(error) + g.ki.cwiseProduct(integral_) + g.kd.cwiseProduct(rate));
  return PidStatus::Ok;
}

}  // namespace thetad::reference
