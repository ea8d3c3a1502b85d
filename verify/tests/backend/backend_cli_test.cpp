// `thetad --version` names the BLAS/LAPACK the tool loaded and shows it pinned to one thread
// (thetad/lapack_backend.hpp). Under ci/test (THETAD_TEST_BACKEND set) the named backend must
// be the one the run selected.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "../campaign/cli_support.hpp"

namespace {

std::filesystem::path log_dir(const std::string& name) {
  return std::filesystem::path(testing::TempDir()) / ("thetad_backend_cli_" + name);
}

TEST(BackendCli, VersionNamesTheLoadedBlasLapackAndOneThread) {
  const auto r = thetad::test::run_cli({"--version"}, log_dir("version"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("thetad "), std::string::npos) << r.out;
  const auto at = r.out.find("BLAS/LAPACK: ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const std::string line = r.out.substr(at);
  EXPECT_NE(line.find("; BLAS /"), std::string::npos) << line;
  EXPECT_NE(line.find("; LAPACK /"), std::string::npos) << line;
  const char* expected = std::getenv("THETAD_TEST_BACKEND");
  if (expected == nullptr) return;
  const std::string want = expected;
  if (want == "openblas") {
    EXPECT_NE(line.find("OpenBLAS"), std::string::npos) << line;
    // The tool limits OpenBLAS to one thread before anything else (main.cpp).
    EXPECT_NE(line.find(", 1 thread;"), std::string::npos) << line;
  } else if (want == "reference") {
    EXPECT_NE(line.find("reference BLAS/LAPACK"), std::string::npos) << line;
  } else {
    ADD_FAILURE() << "THETAD_TEST_BACKEND=" << want << " is not a backend ci/test knows";
  }
}

}  // namespace
