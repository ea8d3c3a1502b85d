// Bad vehicle data and bad scenario/vehicle pairings are bad input (exit 2, the file,
// line:column and key named, nothing written): a trajectory table that ends before the cutoff
// (load_vehicle), the 6-DOF loader's consistency checks (load_six_dof_vehicle,
// data/vehicle/README.md), the mass dispersion a vehicle can take and the missing 6-DOF file
// (check_scenario_vehicle, vehicle_6dof.hpp). Through the `thetad` CLI.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "thetad/verify/data_dir.hpp"
#include "thetad/verify/vehicle.hpp"
#include "thetad/verify/vehicle_6dof.hpp"

namespace fs = std::filesystem;
namespace tv = thetad::verify;
using thetad::test::run_cli;
using thetad::test::scratch;
using thetad::test::slurp;

namespace {

// A copy of the default vehicle as dir/v.toml with its 6-DOF file, the first match of
// `pattern` in the 6-DOF file replaced by `with` (nothing replaced: no 6-DOF file at all).
fs::path vehicle_copy(const fs::path& dir, const std::string& pattern, const std::string& with, bool six_dof = true) {
  fs::create_directories(dir);
  const fs::path def = tv::default_vehicle_file(), p = dir / "v.toml";
  fs::copy_file(def, p, fs::copy_options::overwrite_existing);
  if (six_dof) {
    const std::string text = slurp(tv::six_dof_file_for(def));
    const std::string edited = std::regex_replace(text, std::regex(pattern), with, std::regex_constants::format_first_only);
    EXPECT_NE(edited, text) << pattern << " not in the 6-DOF file";
    std::ofstream(tv::six_dof_file_for(p), std::ios::binary) << edited;
  }
  return p;
}

// A copy of the default vehicle (and its 6-DOF file) as dir/v.toml whose [trajectory] table
// loses its last `drop` rows and has the first column of its (new) last row printed as
// `last_tau` (empty: kept); `line` receives that row's 1-based line in the copy.
fs::path trajectory_copy(const fs::path& dir, int drop, const std::string& last_tau, long& line) {
  fs::create_directories(dir);
  const fs::path def = tv::default_vehicle_file(), p = dir / "v.toml";
  std::string text = slurp(def);
  const std::size_t rows = text.find("rows = [", text.find("[trajectory]"));
  std::size_t end = text.find("\n]", rows);  // the table's closing bracket
  EXPECT_NE(rows, std::string::npos);
  EXPECT_NE(end, std::string::npos);
  for (int i = 0; i < drop; ++i) {
    const std::size_t prev = text.rfind("\n  [", end - 1);
    text.erase(prev, end - prev);
    end = prev;
  }
  const std::size_t last = text.rfind("\n  [", end - 1) + 4;  // the last row's first number
  if (!last_tau.empty()) text.replace(last, text.find(',', last) - last, last_tau);
  line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(last), '\n');
  std::ofstream(p, std::ios::binary) << text;
  fs::copy_file(tv::six_dof_file_for(def), tv::six_dof_file_for(p), fs::copy_options::overwrite_existing);
  return p;
}

fs::path s01() {
  for (const auto& e : fs::directory_iterator(tv::default_catalog_dir())) {
    if (e.path().filename().string().rfind("S01_", 0) == 0) return e.path();
  }
  return {};
}

// `thetad simulate S01 --vehicle v --out dir/out`: exit 2, stderr names `where` and `what`,
// no output directory.
void expect_bad_input(const fs::path& dir, const fs::path& vehicle, const std::string& where, const std::string& what,
                      const std::string& scenario = "S01") {
  const auto r = run_cli({"simulate", scenario, "--vehicle", vehicle.string(), "--out", (dir / "out").string()}, dir / "log");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(where), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(":0:0:"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace

// Both truths read the trajectory table clamped at its last row: a table whose last tau_s is
// below [vehicle] tau_meco_s (187.5 s) by more than half a unit of its 6th printed digit
// (0.0005 s) is bad input, reported at that row. The table as generate.py wrote it before its
// last row reached the cutoff (last row tau 185.006 s) is the first case.
TEST(VehicleTrajectoryChecks, TableMustReachTheCutoff) {
  const fs::path d = scratch("vehicle_table_end");
  long line = 0;
  const fs::path v = trajectory_copy(d / "short", 1, "", line);
  EXPECT_EQ(slurp(v).find("\n  [187.5,"), std::string::npos);
  expect_bad_input(d / "short", v, v.string() + ":" + std::to_string(line) + ":3:",
                   "key 'trajectory.rows': the last row's tau_s 185.006 ends before [vehicle] tau_meco_s 187.5");
  // 0.001 s short: beyond the rounding
  const fs::path near = trajectory_copy(d / "near", 0, "187.499", line);
  expect_bad_input(d / "near", near, near.string() + ":" + std::to_string(line) + ":3:", "tau_s 187.499 ends before");
  // within the rounding (0.0004 s short), exactly at and past the cutoff: it loads
  for (const std::string tau : {"187.4996", "187.5", "190"}) {
    const fs::path ok = trajectory_copy(d / ("ok" + tau), 0, tau, line);
    EXPECT_NO_THROW((void)tv::load_vehicle(ok)) << tau;
  }
}

// Line numbers: data/vehicle/x33_synthetic_6dof.toml's [six_dof] keys are lines 7-9, the
// first aero row line 33 (the file's layout, generated by data/vehicle/generate.py).
TEST(VehicleSixDofChecks, GrossMassMustEqualTheTableLiftOffMass) {
  const fs::path d = scratch("vehicle_gross");
  const fs::path v = vehicle_copy(d, "gross_mass_kg = 129000.0", "gross_mass_kg = 129001.0");
  expect_bad_input(d, v, tv::six_dof_file_for(v).string() + ":7:", "key 'six_dof.gross_mass_kg'");
  // within the table's printed rounding (6 digits of 129000: +-0.5 kg) it loads
  const fs::path ok = vehicle_copy(d / "ok", "gross_mass_kg = 129000.0", "gross_mass_kg = 129000.4");
  EXPECT_NO_THROW((void)tv::load_vehicle(ok));
}

TEST(VehicleSixDofChecks, PropellantMustBePositive) {
  const fs::path d = scratch("vehicle_prop0");
  const fs::path v = vehicle_copy(d, "propellant_kg = 95950.0", "propellant_kg = 0.0");
  expect_bad_input(d, v, tv::six_dof_file_for(v).string() + ":8:", "key 'six_dof.propellant_kg': must be > 0");
}

// 7.292115e-5 rad/s x 6378137 m x cos(34.9 deg) = 465.101 m/s x 0.820152 = 381.45 m/s on the pad
TEST(VehicleSixDofChecks, CutoffSpeedMustExceedThePadsInertialSpeed) {
  const fs::path d = scratch("vehicle_vcut");
  const fs::path v = vehicle_copy(d, "cutoff_inertial_velocity_m_s = 4355.0", "cutoff_inertial_velocity_m_s = 100.0");
  expect_bad_input(d, v, tv::six_dof_file_for(v).string() + ":9:", "381.5 m/s");
}

TEST(VehicleSixDofChecks, NormalAndSideForceSlopesKeepTheirSigns) {
  const fs::path d = scratch("vehicle_signs");
  const fs::path cn = vehicle_copy(d / "cn", "\\[0\\.0, 0\\.08, 2\\.0944,", "[0.0, 0.08, -2.0944,");
  expect_bad_input(d / "cn", cn, tv::six_dof_file_for(cn).string() + ":33:", "cn_alpha_per_rad must be > 0");
  const fs::path cy = vehicle_copy(d / "cy", "2\\.0944, -0\\.837758\\]", "2.0944, 0.837758]");
  expect_bad_input(d / "cy", cy, tv::six_dof_file_for(cy).string() + ":33:", "cy_beta_per_rad must be < 0");
}

// A legal vehicle (propellant 110 t of 129 t) with a legal scenario (lift-off mass x 0.8): the
// lightest draw leaves no dry mass. Bad input at the scenario's mass_scale, before anything is
// written, for simulate and for campaign.
TEST(VehicleSixDofChecks, MassDispersionBelowThePropellantLoadIsBadInput) {
  const fs::path d = scratch("vehicle_mass_disp");
  const fs::path v = vehicle_copy(d, "propellant_kg = 95950.0", "propellant_kg = 110000.0");
  const fs::path cat = d / "catalog";
  fs::create_directories(cat);
  const std::string body = slurp(s01());
  std::ofstream(cat / "S01_light.toml") << body << "\n[dispersions]\nmass_scale = [0.8, 0.8]\n";
  const long line = 1 + std::count(body.begin(), body.end(), '\n') + 2;  // the appended key's line
  // toml++ places the key's error at its value: line `line`, any column
  const std::string where = (cat / "S01_light.toml").string() + ":" + std::to_string(line) + ":";
  expect_bad_input(d / "sim", v, where, "key 'dispersions.mass_scale'", (cat / "S01_light.toml").string());

  const fs::path out = d / "campaign";
  const auto r = run_cli({"campaign", "--catalog", cat.string(), "--scenarios", "S01", "--controllers", "thetad",
                          "--runs", "1", "--vehicle", v.string(), "--no-report", "--quiet", "--out", out.string()},
                         d / "clog");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(where), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("key 'dispersions.mass_scale'"), std::string::npos) << r.err;
  EXPECT_TRUE(!fs::exists(out) || fs::is_empty(out)) << "campaign wrote into " << out;
}

// No 6-DOF file beside the vehicle: both commands name the file's real path, no fake position.
TEST(VehicleSixDofChecks, MissingSixDofFileIsNamedByItsPath) {
  const fs::path d = scratch("vehicle_no6dof");
  const fs::path v = vehicle_copy(d, "", "", false);
  const std::string six = tv::six_dof_file_for(v).string();
  expect_bad_input(d / "sim", v, six + ": 6-DOF vehicle data file not found", "S01");
  const fs::path out = d / "campaign";
  const auto r = run_cli({"campaign", "--scenarios", "S01", "--controllers", "thetad", "--runs", "1", "--vehicle",
                          v.string(), "--no-report", "--quiet", "--out", out.string()},
                         d / "clog");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(six + ": 6-DOF vehicle data file not found"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(":0:0:"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("<vehicle stem>"), std::string::npos) << r.err;
}
