// Label `slow` (not in CI): the default campaign, data/campaigns/default.toml, as ci/campaign runs it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

TEST(CampaignSlow, DefaultCampaignCompletesWithSummaryAndReport) {
  const fs::path d = thetad::test::scratch("default_campaign");
  const auto r = thetad::test::run_cli({"campaign", "--out", (d / "out").string()}, d / "log");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json s = json::parse(thetad::test::slurp(d / "out/summary.json"));
  EXPECT_EQ(s["config"]["controllers"].size(), 4u);
  EXPECT_EQ(s["scenarios"].size(), 46u);
  EXPECT_TRUE(fs::is_regular_file(d / "out/report.md"));
  // theta-D is the product: it must pass every run of every scenario.
  EXPECT_DOUBLE_EQ(s["controllers"]["thetad"]["pass_rate"].get<double>(), 1.0) << r.out;
  fs::remove_all(d);
}
