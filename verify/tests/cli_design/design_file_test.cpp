// The design-file loader (verify/lib/include/thetad/verify/design_file.hpp).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // GCC 12 false positive in Eigen rcond (CareSolver<9>)
#pragma GCC diagnostic ignored "-Wrestrict"  // GCC 12 false positive on "literal" + std::string at -O3
#endif
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include "thetad/verify/design_file.hpp"
#include "thetad/verify/simulation.hpp"
#include "tolerance.hpp"

namespace {

namespace tv = thetad::verify;
namespace tol = thetad::test::tol;

std::string good() {
  std::ifstream f(tv::default_design_file());
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Position of `s` where it starts a line: the shipped file's header comment repeats the
// key names, and an edit must hit the key itself, not its documentation.
std::size_t key_pos(const std::string& t, const std::string& s) {
  const auto p = t.find("\n" + s);
  if (p == std::string::npos) throw std::logic_error("test fixture: no line starts with " + s);
  return p + 1;
}

TEST(DesignFile, ShippedDesignIsTheRecoveredPaperDesign) {
  const tv::DesignFile f = tv::load_design_file(tv::default_design_file());
  const thetad::RlvDesignParameters dflt;  // DESIGN §5 values
  EXPECT_EQ(f.model, "rlv_attitude");
  // degrees -> radians in the loader and here: a product and a quotient each, k = 2
  EXPECT_NEAR(f.parameters.attitude0(1), 85.0 * std::numbers::pi / 180.0, tol::bound(2, 85.0 * std::numbers::pi / 180.0));
  EXPECT_EQ(f.parameters.q_diag, dflt.q_diag);
  EXPECT_EQ(f.parameters.g_omega, dflt.g_omega);
  EXPECT_EQ(f.parameters.terms, 2);
  EXPECT_EQ(f.parameters.k, dflt.k);
  EXPECT_EQ(f.parameters.a, dflt.a);
  EXPECT_NEAR(f.parameters.pitch_guard, 88.0 * std::numbers::pi / 180.0, tol::bound(2, 88.0 * std::numbers::pi / 180.0));
  EXPECT_EQ(f.make_lqr_design().terms, 0);
  EXPECT_EQ(f.make_design().input_form, thetad::InputForm::ScheduledG);
}

TEST(DesignFile, UnknownKeyIsRejectedAtItsLineAndColumn) {
  std::string t = good();
  t += "\n[series2]\nterms = 1\n";
  try {
    (void)tv::parse_design_file(t, "mem.toml");
    FAIL() << "no error";
  } catch (const tv::InputError& e) {
    EXPECT_EQ(e.file, "mem.toml");
    EXPECT_GT(e.line, 40u);
    EXPECT_GT(e.column, 0u);
    EXPECT_NE(std::string(e.what()).find("series2"), std::string::npos) << e.what();
  }
}

TEST(DesignFile, SyntaxErrorCarriesTomlPosition) {
  try {
    (void)tv::parse_design_file("[design]\nformat = \n", "bad.toml");
    FAIL() << "no error";
  } catch (const tv::InputError& e) {
    EXPECT_EQ(e.line, 2u);
    EXPECT_GT(e.column, 0u);
  }
}

TEST(DesignFile, ZeroTermsAndOptionalTablesAreAccepted) {
  std::string t = good();
  t.replace(key_pos(t, "terms = 2"), 9, "terms = 0");
  t.replace(key_pos(t, "k = [1.0, 1.0]"), 14, "k = []");
  t.replace(key_pos(t, "a = [0.01, 0.01]"), 16, "");
  const auto care = key_pos(t, "[care]");
  t = t.substr(0, care);
  const tv::DesignFile f = tv::parse_design_file(t, "lqr.toml");
  EXPECT_EQ(f.parameters.terms, 0);
  EXPECT_TRUE(f.parameters.care_scaling);
  EXPECT_EQ(f.parameters.t0_refinement_steps, 2);
  std::string bad = t;
  bad.replace(key_pos(bad, "k = []"), 6, "k = [1.0]");
  EXPECT_THROW((void)tv::parse_design_file(bad, "x.toml"), tv::InputError);
}

TEST(DesignFile, SemanticErrorsNameTheKey) {
  auto expect_error = [](const std::string& text, const std::string& needle) {
    try {
      (void)tv::parse_design_file(text, "sem.toml");
      ADD_FAILURE() << "no error for " << needle;
    } catch (const tv::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_GT(e.line, 0u);
    }
  };
  std::string t = good();
  expect_error(std::string(t).replace(key_pos(t, "format = \"thetad-design\""), 24, "format = \"other\""), "design.format");
  expect_error(std::string(t).replace(key_pos(t, "version = 1"), 11, "version = 2"), "design.version");
  expect_error(std::string(t).replace(key_pos(t, "model = \"rlv_attitude\""), 22, "model = \"car\""), "design.model");
  expect_error(std::string(t).replace(key_pos(t, "a = [0.01, 0.01]"), 16, "a = [0.01, -0.01]"), "series.a");
  expect_error(std::string(t).replace(key_pos(t, "theta_deg = 85.0"), 16, "theta_deg = 89.0"), "pitch_guard");
  expect_error(std::string(t).replace(key_pos(t, "scale = true"), 12, "scale = 1"), "care.scale");
  expect_error(std::string(t).replace(key_pos(t, "t0_refinement_steps = 2"), 23, "t0_refinement_steps = -1"),
               "care.t0_refinement_steps");
  expect_error(std::string(t).replace(key_pos(t, "  [0.0, 1.0e-3, 0.0],\n"), 23, ""), "g_omega");
  expect_error(std::string(t).replace(key_pos(t, "  [0.0, 1.0e-3, 0.0],"), 22, "  7.0,"), "g_omega");
  expect_error(std::string(t).replace(key_pos(t, "q_diag = [150.0"), 15, "q_diag = [-150.0"), "weights.q_diag");
  expect_error(std::string(t).replace(key_pos(t, "terms = 2"), 9, "terms = 0"), "series.k");
}

}  // namespace
