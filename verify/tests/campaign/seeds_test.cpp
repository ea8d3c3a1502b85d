// Per-run seed derivation (campaign.hpp): splitmix64 chain over (seed, ID, run).
#include <gtest/gtest.h>

#include <set>
#include <string>

#include <fmt/format.h>

#include "thetad/verify/campaign.hpp"

namespace tv = thetad::verify;

// Vigna's reference splitmix64.c seeded with state 0 returns 0xe220a8397b1dcdaf first.
TEST(Seeds, Splitmix64MatchesReferenceGeneratorFirstOutputs) {
  EXPECT_EQ(tv::splitmix64(0), 0xe220a8397b1dcdafULL);
  // Second output: the state advanced by one golden gamma.
  EXPECT_EQ(tv::splitmix64(0x9e3779b97f4a7c15ULL), 0x6e789e6aa1b965f4ULL);
}

TEST(Seeds, DerivedSeedsOfFullCampaignAreDistinct) {
  std::set<std::uint64_t> seen;
  for (int s = 1; s <= 46; ++s) {
    for (int k = 0; k < 1000; ++k) seen.insert(tv::derive_seed(20040101, fmt::format("S{:02d}", s), k));
  }
  EXPECT_EQ(seen.size(), 46u * 1000u);
}

TEST(Seeds, DerivedSeedChangesWithEachInput) {
  const auto base = tv::derive_seed(1, "S01", 0);
  EXPECT_NE(base, tv::derive_seed(2, "S01", 0));
  EXPECT_NE(base, tv::derive_seed(1, "S02", 0));
  EXPECT_NE(base, tv::derive_seed(1, "S01", 1));
  EXPECT_NE(tv::derive_seed(1, "S1", 0), tv::derive_seed(1, "S01", 0));
}

TEST(Seeds, DerivedSeedFollowsDocumentedChain) {
  // The chain as documented in campaign.hpp and verify/README.md, written out.
  std::uint64_t h = tv::splitmix64(7);
  h = tv::splitmix64(h ^ 'S');
  h = tv::splitmix64(h ^ '4');
  h = tv::splitmix64(h ^ '2');
  EXPECT_EQ(tv::derive_seed(7, "S42", 3), tv::splitmix64(h ^ 3u));
}
