// thetad/lapack_backend.hpp: the process names the BLAS/LAPACK it really loaded, and the
// thread limit takes effect. ci/test runs this binary once per backend with THETAD_TEST_BACKEND
// set to the backend it selected through LD_LIBRARY_PATH; the test then also proves the
// selection worked (so a run "under OpenBLAS" cannot silently be a run under the reference).
#include "thetad/lapack_backend.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "thetad/care.hpp"

namespace fs = std::filesystem;

namespace {

std::vector<fs::path> ld_library_dirs() {
  std::vector<fs::path> out;
  const char* v = std::getenv("LD_LIBRARY_PATH");
  if (v == nullptr) return out;
  std::stringstream ss(v);
  std::string item;
  while (std::getline(ss, item, ':')) {
    std::error_code ec;
    if (!item.empty()) out.push_back(fs::canonical(item, ec));
  }
  return out;
}

bool in_one_of(const fs::path& file, const std::vector<fs::path>& dirs) {
  for (const auto& d : dirs) {
    if (file.parent_path() == d) return true;
  }
  return false;
}

TEST(LapackBackend, NamesTheMappedSharedObjectsThatHoldDgemmAndDgees) {
  // Make sure LAPACK has been called at least once (it is linked either way).
  const Eigen::Matrix2d A{{0.0, 1.0}, {0.0, 0.0}};
  const Eigen::Matrix<double, 2, 1> B{0.0, 1.0};
  const auto r = thetad::solve_care(A, B, Eigen::Matrix2d::Identity(), Eigen::Matrix<double, 1, 1>::Identity());
  ASSERT_TRUE(r.ok());

  const thetad::LapackBackend b = thetad::loaded_lapack_backend();
  ASSERT_FALSE(b.blas_object.empty());
  ASSERT_FALSE(b.lapack_object.empty());
  EXPECT_TRUE(fs::is_regular_file(b.blas_object)) << b.blas_object;
  EXPECT_TRUE(fs::is_regular_file(b.lapack_object)) << b.lapack_object;
  EXPECT_NE(b.family, "unknown") << thetad::describe(b);
  EXPECT_FALSE(b.description.empty());
  const std::string line = thetad::describe(b);
  EXPECT_NE(line.find(b.blas_object), std::string::npos) << line;
  EXPECT_NE(line.find(b.lapack_object), std::string::npos) << line;
  std::cout << "loaded: " << line << '\n';
}

TEST(LapackBackend, IsTheBackendThisRunSelected) {
  const char* expected = std::getenv("THETAD_TEST_BACKEND");
  if (expected == nullptr) GTEST_SKIP() << "THETAD_TEST_BACKEND not set (ci/test sets it per backend)";
  const thetad::LapackBackend b = thetad::loaded_lapack_backend();
  EXPECT_EQ(b.family, expected) << thetad::describe(b);
  // ... and the objects come from the directories LD_LIBRARY_PATH selected.
  const auto dirs = ld_library_dirs();
  ASSERT_FALSE(dirs.empty()) << "ci/test selects the backend with LD_LIBRARY_PATH";
  EXPECT_TRUE(in_one_of(b.blas_object, dirs)) << b.blas_object;
  EXPECT_TRUE(in_one_of(b.lapack_object, dirs)) << b.lapack_object;
}

TEST(LapackBackend, ThreadLimitTakesEffect) {
  const thetad::LapackBackend before = thetad::loaded_lapack_backend();
  ASSERT_TRUE(thetad::limit_lapack_threads(1)) << thetad::describe(before);
  const thetad::LapackBackend one = thetad::loaded_lapack_backend();
  if (one.family == "reference") {
    EXPECT_EQ(one.threads, 1);  // single-threaded by construction
    return;
  }
  if (one.threads < 0) GTEST_SKIP() << "no thread count reported by " << one.description;
  EXPECT_EQ(one.threads, 1) << one.description;
  // The control is real, not a constant: ask for two where the machine has two.
  if (std::thread::hardware_concurrency() >= 2) {
    ASSERT_TRUE(thetad::limit_lapack_threads(2));
    EXPECT_EQ(thetad::loaded_lapack_backend().threads, 2);
    ASSERT_TRUE(thetad::limit_lapack_threads(1));
    EXPECT_EQ(thetad::loaded_lapack_backend().threads, 1);
  }
}

}  // namespace
