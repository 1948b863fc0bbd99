// NormalSource over 2^27 ≈ 1.3·10^8 variates (label slow, outside the sanitizer stage): the mass
// beyond 4σ and 5σ (≈ 77 expected beyond 5σ), the moments and correlations at that size, and the
// Anderson–Darling test on 10^7. test_normal.cpp runs the same checks on 4·10^6.
#include "normal_stats.h"

#include <gtest/gtest.h>

using namespace isd::sim::test;

TEST(NormalSourceSlow, TailsMomentsCorrelations) {
  const auto x = draw(2024, std::size_t{1} << 27, 1 << 20);
  for (double t : {3.0, 3.6541528853610088, 4.0, 4.5, 5.0}) expect_tail_mass(x, t, 4.5);
  expect_normal_moments(x, 4.5);
  for (std::size_t lag : {1u, 7u, 8u, 9u, 1024u, 1u << 20}) expect_uncorrelated(x, lag, 4.5);
}

TEST(NormalSourceSlow, AndersonDarling) {
  const auto x = draw(2025, 10'000'000);
  EXPECT_LT(anderson_darling(x), 6.0);
  EXPECT_LT(kolmogorov_smirnov(x), 1.95);
}
