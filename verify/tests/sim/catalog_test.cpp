// Scenario catalog, loader errors (bad-input corpus) and the synthetic vehicle data.
#include "thetad/verify/simulation.hpp"
#include "thetad/verify/vehicle.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

namespace {

namespace fs = std::filesystem;
using namespace thetad::verify;
using ::testing::HasSubstr;
using ::testing::StartsWith;

fs::path bad_dir() { return fs::path(THETAD_SOURCE_DIR) / "verify" / "tests" / "sim" / "bad_inputs"; }

TEST(Catalog, AllFortySixScenariosLoadWithStableIdsInOrder) {
  const auto cat = load_catalog();
  ASSERT_EQ(cat.size(), 46u);
  std::set<std::string> families;
  for (std::size_t i = 0; i < cat.size(); ++i) {
    const std::string id = (i + 1 < 10 ? "S0" : "S") + std::to_string(i + 1);
    EXPECT_EQ(cat[i].id, id);
    EXPECT_FALSE(cat[i].description.empty()) << id;
    EXPECT_THAT(fs::path(cat[i].source_file).filename().string(), StartsWith(id + "_"));
    families.insert(cat[i].family);
  }
  EXPECT_EQ(families, (std::set<std::string>{"nominal", "engine", "surface", "wind", "dispersion", "combined"}));
}

TEST(Catalog, ContainsThePapersThreeCases) {
  const auto cat = load_catalog();
  const Scenario& nominal = find_scenario(cat, "S01");
  EXPECT_FALSE(nominal.power_pack_out.has_value());
  EXPECT_TRUE(nominal.locks.empty());
  EXPECT_TRUE(nominal.thrust_reduction);
  const Scenario& ppo = find_scenario(cat, "s05");  // ids are case-insensitive
  ASSERT_TRUE(ppo.power_pack_out.has_value());
  EXPECT_DOUBLE_EQ(ppo.power_pack_out->time_s, 105.0);
  EXPECT_DOUBLE_EQ(ppo.power_pack_out->thrust_fraction, 0.5);
  const Scenario& lock = find_scenario(cat, "S08");
  ASSERT_EQ(lock.locks.size(), 1u);
  EXPECT_EQ(lock.locks[0].effector, Effector::RightInboardElevon);
  EXPECT_DOUBLE_EQ(lock.locks[0].angle_deg, 10.0);
  EXPECT_DOUBLE_EQ(lock.locks[0].start_s, 50.0);
  EXPECT_DOUBLE_EQ(lock.locks[0].duration_s, 30.0);
}

TEST(Catalog, FindByPathAndUnknownIdError) {
  const auto cat = load_catalog();
  EXPECT_EQ(&find_scenario(cat, cat[4].source_file), &cat[4]);
  EXPECT_THROW((void)find_scenario(cat, "S99"), InputError);
  EXPECT_EQ(resolve_scenario("S08").id, "S08");
  EXPECT_EQ(resolve_scenario(cat[9].source_file).id, "S10");
}

TEST(Catalog, EffectorNamesRoundTrip) {
  for (int j = 0; j < kNumEffectors; ++j) {
    const auto e = static_cast<Effector>(j);
    EXPECT_EQ(parse_effector(to_string(e)), e);
  }
  EXPECT_FALSE(parse_effector("right_canard").has_value());
}

// Every file of verify/tests/sim/bad_inputs/ starts with "# expect: <text>"; loading it
// must throw InputError whose message is "<path>:<line>:<col>: ..." and contains <text>.
TEST(Catalog, BadInputCorpusGivesTheDocumentedErrors) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(bad_dir())) {
    if (e.path().extension() != ".toml") continue;
    std::ifstream in(e.path());
    std::string first;
    std::getline(in, first);
    ASSERT_THAT(first, StartsWith("# expect: ")) << e.path();
    const std::string expect = first.substr(10);
    try {
      (void)load_scenario(e.path());
      ADD_FAILURE() << e.path() << " loaded without error";
    } catch (const InputError& err) {
      EXPECT_THAT(err.what(), StartsWith(e.path().string() + ":")) << e.path();
      EXPECT_THAT(err.what(), HasSubstr(expect)) << e.path();
      EXPECT_GT(err.line, 0u) << e.path();
    }
    ++n;
  }
  EXPECT_GE(n, 12);
}

TEST(Catalog, MissingFileIsAnInputError) {
  EXPECT_THROW((void)load_scenario("/nonexistent/S01.toml"), InputError);
  EXPECT_THROW((void)load_catalog("/nonexistent"), InputError);
  EXPECT_THROW((void)parse_controller("mpc"), InputError);
  EXPECT_EQ(parse_controller("ThetaD"), ControllerKind::ThetaD);
  EXPECT_EQ(to_string(ControllerKind::Lqr), "lqr");
}

// The synthetic vehicle has the orders of magnitude the paper states.
TEST(Vehicle, SyntheticDataHasThePapersOrdersOfMagnitude) {
  const Vehicle v = load_vehicle();
  for (double tau : {0.0, 100.0, v.tau_meco_s}) {
    const Eigen::Matrix3d Iinv = v.inertia(tau).inverse();
    for (int i = 0; i < 3; ++i) {
      EXPECT_GT(Iinv(i, i), 1e-7);  // "inverse inertias of order 1e-6"
      EXPECT_LT(Iinv(i, i), 3e-6);
    }
  }
  // nominal cutoff: full throttle to 150 s, then the reduced throttle: ~200 s
  const double t_cut = v.thrust_reduction_time_s + v.thrust_reduction_ramp_s +
                       (v.tau_meco_s - v.thrust_reduction_time_s - v.thrust_reduction_ramp_s * (1 + v.thrust_reduction_throttle) / 2) /
                           v.thrust_reduction_throttle;
  EXPECT_NEAR(t_cut, 200.0, 5.0);
  EXPECT_GT(v.max_q_time_s, 30.0);
  EXPECT_LT(v.max_q_time_s, 90.0);
  // guidance starts vertical
  EXPECT_DOUBLE_EQ(v.guidance(kPitchCmd, 0.0), 90.0);
  EXPECT_LT(v.guidance(kPitchCmd, v.trajectory(kVelocity, 15.0)), 85.5);  // below ~85 deg about 15 s in
}

}  // namespace
