#include "thetad/verify/vehicle.hpp"
#include "thetad/verify/data_dir.hpp"
#include "thetad/verify/vehicle_6dof.hpp"

#include "toml_strict.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace thetad::verify {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}

Table::Table(std::vector<double> x, std::vector<std::vector<double>> columns) : x_(std::move(x)), cols_(std::move(columns)) {
  if (x_.size() < 2) throw std::invalid_argument("Table: x needs at least 2 entries");
  for (std::size_t i = 1; i < x_.size(); ++i) {
    if (!(x_[i] > x_[i - 1])) throw std::invalid_argument("Table: x must be strictly increasing");
  }
  for (const auto& c : cols_) {
    if (c.size() != x_.size()) throw std::invalid_argument("Table: every column needs x.size() entries");
  }
  // Segment slopes once (slope_at() runs every integration step); the same expression
  // as slope(), so the values are identical.
  slopes_.reserve(cols_.size());
  for (const auto& c : cols_) {
    std::vector<double> s(x_.size() - 1);
    for (std::size_t i = 0; i + 1 < x_.size(); ++i) s[i] = (c[i + 1] - c[i]) / (x_[i + 1] - x_[i]);
    slopes_.push_back(std::move(s));
  }
}

std::size_t Table::segment(double x) const noexcept {
  // index i with x_[i] <= x < x_[i+1], clamped to [0, n-2]
  auto it = std::upper_bound(x_.begin(), x_.end(), x);
  std::size_t i = it == x_.begin() ? 0 : static_cast<std::size_t>(it - x_.begin()) - 1;
  return std::min(i, x_.size() - 2);
}

double Table::operator()(int column, double x) const noexcept {
  const auto& c = cols_[static_cast<std::size_t>(column)];
  if (!(x > x_.front())) return c.front();
  if (x >= x_.back()) return c.back();
  const std::size_t i = segment(x);
  const double f = (x - x_[i]) / (x_[i + 1] - x_[i]);
  return c[i] + f * (c[i + 1] - c[i]);
}

double Table::slope(int column, double x) const noexcept {
  if (!(x > x_.front()) || x >= x_.back()) return 0.0;
  const auto& c = cols_[static_cast<std::size_t>(column)];
  const std::size_t i = segment(x);
  return (c[i + 1] - c[i]) / (x_[i + 1] - x_[i]);
}

Table::Point Table::locate(double x, const Point& hint) const noexcept {
  Point p;
  if (!(x > x_.front())) return p;  // side -1 (also NaN, as operator() returns the front)
  const std::size_t last = x_.size() - 1;
  if (x >= x_.back()) {
    p.side = 1;
    p.i = last - 1;
    return p;
  }
  // x_front < x < x_back: walk from the hint to the segment with x_i <= x < x_{i+1}
  // (the one upper_bound finds in segment()); binary search if the hint is far off.
  std::size_t i = std::min(hint.i, last - 1);
  if (!(x >= x_[i] && x < x_[i + 1])) {
    if (i + 2 <= last && x >= x_[i + 1] && x < x_[i + 2]) {
      ++i;
    } else {
      i = segment(x);
    }
  }
  p.side = 0;
  p.i = i;
  p.f = (x - x_[i]) / (x_[i + 1] - x_[i]);
  return p;
}

Table::Point Table::locate(double x) const noexcept { return locate(x, Point{}); }

Eigen::Matrix3d Vehicle::inertia(const Table::Point& p) const noexcept {
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  I(0, 0) = trajectory.at(kIxx, p);
  I(1, 1) = trajectory.at(kIyy, p);
  I(2, 2) = trajectory.at(kIzz, p);
  I(0, 2) = I(2, 0) = -trajectory.at(kIxz, p);
  return I;
}

Eigen::Matrix3d Vehicle::inertia_slope(const Table::Point& p) const noexcept {
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  I(0, 0) = trajectory.slope_at(kIxx, p);
  I(1, 1) = trajectory.slope_at(kIyy, p);
  I(2, 2) = trajectory.slope_at(kIzz, p);
  I(0, 2) = I(2, 0) = -trajectory.slope_at(kIxz, p);
  return I;
}

Eigen::Matrix3d Vehicle::inertia(const Table::Point& p, const Eigen::Vector4d& s) const noexcept {
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  J(0, 0) = trajectory.at(kIxx, p) * s[0];
  J(1, 1) = trajectory.at(kIyy, p) * s[1];
  J(2, 2) = trajectory.at(kIzz, p) * s[2];
  J(0, 2) = J(2, 0) = -trajectory.at(kIxz, p) * s[3];
  return J;
}

Eigen::Matrix3d Vehicle::inertia_rate(const Table::Point& p, const Eigen::Vector4d& s, double dtau_dt) const noexcept {
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  J(0, 0) = trajectory.slope_at(kIxx, p) * s[0];
  J(1, 1) = trajectory.slope_at(kIyy, p) * s[1];
  J(2, 2) = trajectory.slope_at(kIzz, p) * s[2];
  J(0, 2) = J(2, 0) = -trajectory.slope_at(kIxz, p) * s[3];
  J *= dtau_dt;
  return J;
}

Eigen::Matrix3d Vehicle::inertia(double tau) const noexcept {
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  I(0, 0) = trajectory(kIxx, tau);
  I(1, 1) = trajectory(kIyy, tau);
  I(2, 2) = trajectory(kIzz, tau);
  I(0, 2) = I(2, 0) = -trajectory(kIxz, tau);
  return I;
}

Eigen::Matrix3d Vehicle::inertia_slope(double tau) const noexcept {
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  I(0, 0) = trajectory.slope(kIxx, tau);
  I(1, 1) = trajectory.slope(kIyy, tau);
  I(2, 2) = trajectory.slope(kIzz, tau);
  I(0, 2) = I(2, 0) = -trajectory.slope(kIxz, tau);
  return I;
}

std::filesystem::path default_vehicle_file() { return data_dir() / "vehicle" / "x33_synthetic.toml"; }

namespace {

using detail::StrictTable;

Table read_table(StrictTable& st, const std::vector<std::string>& expected_columns) {
  const toml::array& cols = st.array("columns");
  std::vector<std::string> names;
  for (const auto& c : cols) names.push_back(st.string_of(c, "columns"));
  if (names != expected_columns) {
    std::string want;
    for (const auto& e : expected_columns) want += (want.empty() ? "" : ", ") + e;
    st.fail("columns", "expected columns [" + want + "]");
  }
  const toml::array& rows = st.array("rows");
  std::vector<double> x;
  std::vector<std::vector<double>> data(names.size() - 1);
  for (const auto& r : rows) {
    const toml::array* ra = r.as_array();
    if (!ra) detail::fail_at(st.file(), r.source(), st.full("rows"), "expected an array row");
    auto v = st.numbers_of(*ra, "rows", static_cast<int>(names.size()));
    if (!x.empty() && !(v[0] > x.back())) {
      detail::fail_at(st.file(), r.source(), st.full("rows"), "first column must be strictly increasing");
    }
    x.push_back(v[0]);
    for (std::size_t j = 1; j < v.size(); ++j) data[j - 1].push_back(v[j]);
  }
  if (x.size() < 2) st.fail("rows", "need at least 2 rows");
  st.finish();
  return Table(std::move(x), std::move(data));
}

// Both truths read the trajectory table clamped at its last row (Table::operator()), so a table
// that ends before the cutoff would hold its inertia, thrust-line offset (and, for the rotational
// truth, qbar, Mach, speed) constant over the last stretch of the burn. The last row's tau must
// reach tau_meco_s to within half a unit of the 6th significant digit data/vehicle/generate.py
// prints ("%.6g"): 0.0005 s at 187.5 s. Reported at the last row.
void check_trajectory_reaches_cutoff(const StrictTable& s, const Vehicle& v) {
  const double last = v.trajectory.x_back();
  const double half_digit = last > 0.0 ? 0.5 * std::pow(10.0, std::floor(std::log10(last)) - 5.0) : 0.0;
  if (last >= v.tau_meco_s - half_digit) return;
  const toml::array& rows = *s.raw().get("rows")->as_array();
  detail::fail_at(s.file(), rows.back().source(), s.full("rows"),
                  fmt::format("the last row's tau_s {} ends before [vehicle] tau_meco_s {} by more than its printed "
                              "rounding ({} s): the table must reach the cutoff",
                              last, v.tau_meco_s, half_digit));
}

void parse_vehicle_section(StrictTable& top, const std::string& fname, Vehicle& v) {
  StrictTable s(top.table("vehicle"), fname, "vehicle");
  v.name = s.string("name");
  v.tau_meco_s = s.number("tau_meco_s", 1.0, 1e4);
  v.thrust_reduction_time_s = s.number("thrust_reduction_time_s", 0.0, 1e4);
  v.thrust_reduction_ramp_s = s.number("thrust_reduction_ramp_s", 1e-3, 100.0);
  v.thrust_reduction_throttle = s.number("thrust_reduction_throttle", 0.1, 1.0);
  v.engine_lag_s = s.number("engine_lag_s", 1e-4, 10.0);
  v.surface_lag_s = s.number("surface_lag_s", 1e-4, 10.0);
  s.finish();
}

void parse_aero(StrictTable& top, const std::string& fname, Vehicle& v) {
  StrictTable s(top.table("aero"), fname, "aero");
  v.pitch_per_alpha_m3 = s.number("pitch_per_alpha_m3", -1e5, 1e5);
  v.yaw_per_beta_m3 = s.number("yaw_per_beta_m3", -1e5, 1e5);
  v.roll_per_beta_m3 = s.number("roll_per_beta_m3", -1e5, 1e5);
  s.finish();
}

// One [[effector]] entry; marks its slot in `seen` and stores it in v.effectors.
void parse_effector_entry(const toml::node& e, const std::string& fname, std::array<bool, kNumEffectors>& seen,
                          Vehicle& v) {
  const toml::table* et = e.as_table();
  if (!et) detail::fail_at(fname, e.source(), "effector", "expected a table");
  StrictTable s(*et, fname, "effector");
  const std::string name = s.string("name");
  auto id = parse_effector(name);
  if (!id) s.fail("name", "unknown effector name '" + name + "'");
  const int k = static_cast<int>(*id);
  if (seen[static_cast<std::size_t>(k)]) s.fail("name", "duplicate effector '" + name + "'");
  seen[static_cast<std::size_t>(k)] = true;
  EffectorData d;
  d.name = name;
  const std::string kind = s.string("kind");
  const bool want_engine = k >= kNumAeroSurfaces;
  if (kind != (want_engine ? "engine" : "surface")) {
    s.fail("kind", std::string("must be '") + (want_engine ? "engine" : "surface") + "' for " + name);
  }
  d.engine = want_engine;
  if (d.engine) {
    d.min = s.number("min", -1.0, 0.0);
    d.max = s.number("max", 0.0, 1.0);
    d.rate = s.number("rate_per_s", 1e-6, 100.0);
    auto r = s.numbers("position_m", 3, -100.0, 100.0);
    auto dir = s.numbers("direction", 3, -1.0, 1.0);
    const Eigen::Vector3d rv(r[0], r[1], r[2]);
    Eigen::Vector3d dv(dir[0], dir[1], dir[2]);
    if (dv.norm() < 0.5) s.fail("direction", "must be a unit vector");
    dv.normalize();
    d.moment = rv.cross(dv);
  } else {
    d.min = s.number("min_deg", -90.0, 0.0) * kDeg;
    d.max = s.number("max_deg", 0.0, 90.0) * kDeg;
    d.rate = s.number("rate_deg_s", 1e-3, 1000.0) * kDeg;
    auto m = s.numbers("moment_m3", 3, -1e5, 1e5);
    d.moment = Eigen::Vector3d(m[0], m[1], m[2]);
  }
  s.finish();
  v.effectors[static_cast<std::size_t>(k)] = d;
}

void parse_effectors(StrictTable& top, const std::string& fname, Vehicle& v) {
  const toml::array& effs = top.array("effector");
  std::array<bool, kNumEffectors> seen{};
  for (const auto& e : effs) parse_effector_entry(e, fname, seen, v);
  for (int k = 0; k < kNumEffectors; ++k) {
    if (!seen[static_cast<std::size_t>(k)]) {
      top.fail("effector", "missing effector '" + std::string(to_string(static_cast<Effector>(k))) + "'");
    }
  }
}

}  // namespace

Vehicle load_vehicle(const std::filesystem::path& file) {
  const std::string fname = file.string();
  toml::table root = detail::parse_toml_file(file);
  StrictTable top(root, fname, "");
  Vehicle v;
  parse_vehicle_section(top, fname, v);
  parse_aero(top, fname, v);
  {
    StrictTable s(top.table("trajectory"), fname, "trajectory");
    v.trajectory = read_table(s, {"tau_s", "t_nominal_s", "altitude_m", "velocity_m_s", "mach", "qbar_pa",
                                  "thrust_full_n", "mass_kg", "ixx", "iyy", "izz", "ixz", "thrust_z_offset_m"});
    check_trajectory_reaches_cutoff(s, v);
  }
  {
    StrictTable s(top.table("guidance"), fname, "guidance");
    v.guidance = read_table(s, {"velocity_m_s", "roll_deg", "pitch_deg", "yaw_deg"});
  }
  parse_effectors(top, fname, v);
  top.finish();
  // Derived: nominal max-q time.
  const auto& q = v.trajectory.column(kQbar);
  const auto imax = static_cast<std::size_t>(std::max_element(q.begin(), q.end()) - q.begin());
  v.max_q_time_s = v.trajectory.column(kTNominal)[imax];
  if (std::error_code ec; std::filesystem::is_regular_file(six_dof_file_for(file), ec)) {
    const double m0 = v.trajectory.x_front() == 0.0 ? v.trajectory.column(kMass).front() : v.trajectory(kMass, 0.0);
    v.six_dof = std::make_shared<const SixDofVehicle>(load_six_dof_vehicle(six_dof_file_for(file), m0));
  }
  return v;
}

}  // namespace thetad::verify
