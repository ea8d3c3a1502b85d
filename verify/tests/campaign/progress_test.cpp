// Progress bar text and quiet mode (progress.hpp).
#include <gtest/gtest.h>

#include <cstdio>

#include "thetad/verify/progress.hpp"

namespace tv = thetad::verify;

TEST(Progress, FormatShowsDoneTotalElapsedAndEta) {
  // 25 of 100 done after 30 s: 75 remaining at 1.2 s each -> ETA 90 s.
  const std::string s = tv::ProgressBar::format(25, 100, 0, 30.0, 20);
  EXPECT_NE(s.find("25/100"), std::string::npos) << s;
  EXPECT_NE(s.find("elapsed 30s"), std::string::npos) << s;
  EXPECT_NE(s.find("ETA 1m30s"), std::string::npos) << s;
  EXPECT_NE(s.find("[#####...............]"), std::string::npos) << s;
  EXPECT_EQ(s.find("failed"), std::string::npos);
  EXPECT_NE(tv::ProgressBar::format(1, 2, 1, 1.0).find("failed 1"), std::string::npos);
}

TEST(Progress, DurationFormatting) {
  EXPECT_EQ(tv::format_duration(45.2), "45s");
  EXPECT_EQ(tv::format_duration(123), "2m03s");
  EXPECT_EQ(tv::format_duration(3723), "1h02m03s");
  EXPECT_EQ(tv::format_duration(-1), "--");
}

TEST(Progress, DisabledBarWritesNothing) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    tv::ProgressBar bar(3, false, f);
    bar.tick();
    bar.tick(true);
    bar.tick();
    EXPECT_EQ(bar.done(), 3u);
  }
  EXPECT_EQ(std::ftell(f), 0L);
  std::fclose(f);
}

TEST(Progress, EnabledBarEndsWithCompleteCountAndNewline) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    tv::ProgressBar bar(2, true, f);
    bar.tick();
    bar.tick();
  }
  std::rewind(f);
  char buf[4096] = {};
  const std::size_t n = std::fread(buf, 1, sizeof buf - 1, f);
  const std::string s(buf, n);
  EXPECT_NE(s.find("2/2 runs 100%"), std::string::npos) << s;
  EXPECT_EQ(s.back(), '\n');
  std::fclose(f);
}
