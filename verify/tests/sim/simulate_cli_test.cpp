// `thetad simulate`: outputs, exit codes, --force, bad inputs write nothing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

int run(const std::string& args) {
  const std::string cmd = std::string(THETAD_EXE) + " " + args + " >/dev/null 2>&1";
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Cli : ::testing::Test {
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() / ("thetad_sim_cli_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
};

TEST_F(Cli, NominalWithThetaDPassesAndWritesMetricsAndHistory) {
  EXPECT_EQ(run("simulate S01 --controller thetad --out " + dir.string()), 0);
  ASSERT_TRUE(fs::exists(dir / "metrics.json"));
  ASSERT_TRUE(fs::exists(dir / "history.csv"));
  EXPECT_THAT(slurp(dir / "metrics.json"), ::testing::HasSubstr("\"passed\": true"));
  EXPECT_THAT(slurp(dir / "history.csv"), ::testing::StartsWith("time_s,cmd_roll_deg"));
}

TEST_F(Cli, RefusesANonEmptyDirectoryUnlessForced) {
  fs::create_directories(dir);
  std::ofstream(dir / "keep.txt") << "x";
  EXPECT_EQ(run("simulate S01 --controller pid --out " + dir.string()), 2);
  EXPECT_FALSE(fs::exists(dir / "metrics.json"));
  EXPECT_EQ(run("simulate S01 --controller pid --force --out " + dir.string()), 0);
  EXPECT_TRUE(fs::exists(dir / "metrics.json"));
}

TEST_F(Cli, SameSeedGivesByteIdenticalMetricsFiles) {
  EXPECT_LE(run("simulate S40 --controller thetad --seed 7 --out " + (dir / "a").string()), 1);
  EXPECT_LE(run("simulate S40 --controller thetad --seed 7 --out " + (dir / "b").string()), 1);
  EXPECT_EQ(slurp(dir / "a" / "metrics.json"), slurp(dir / "b" / "metrics.json"));
}

TEST_F(Cli, BadInputsExitWithTwoAndWriteNothing) {
  const fs::path bad = fs::path(THETAD_SOURCE_DIR) / "verify" / "tests" / "sim" / "bad_inputs";
  for (const auto& e : fs::directory_iterator(bad)) {
    EXPECT_EQ(run("simulate " + e.path().string() + " --controller thetad --out " + dir.string()), 2) << e.path();
    EXPECT_FALSE(fs::exists(dir)) << e.path();
  }
  EXPECT_EQ(run("simulate S99 --controller thetad --out " + dir.string()), 2);
  EXPECT_EQ(run("simulate S01 --controller mpc --out " + dir.string()), 2);
  EXPECT_EQ(run("simulate S01 --controller thetad"), 2);  // --out is required
  EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
