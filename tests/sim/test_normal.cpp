// NormalSource: the pinned bits of its sequence (the same on every build, ISA and compiler), fill
// against operator(), and the statistics of 4·10^6 variates against N(0, 1), each beside its
// standard error. The 10^8-variate version with the 5σ tail is slow_normal_tails.cpp (label slow).
#include "isd/sim/road.h"
#include "normal_stats.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

using namespace isd::sim;
using namespace isd::sim::test;

namespace {

/// FNV-1a over the bit patterns: one number for a whole prefix of the sequence.
std::uint64_t fnv_bits(const std::vector<double>& x) {
  std::uint64_t h = 0xCBF29CE484222325u;
  for (double v : x) {
    std::uint64_t b;
    std::memcpy(&b, &v, sizeof b);
    h = (h ^ b) * 0x100000001B3u;
  }
  return h;
}

}  // namespace

TEST(NormalSource, PinnedBits) {
  // From an independent Python transcription of docs/road.md's generator (xoshiro256++ lanes,
  // splitmix64 seeding, the 256-layer ziggurat read from ziggurat_tables.hpp): exact doubles. A build
  // whose sequence differs in one bit of the first 2^20 variates fails here; tests/sim/CMakeLists.txt
  // runs this test again with each narrower kernel (ISD_NORMAL_KERNEL).
  NormalSource s(1);
  const double first[] = {-0.9691520699935394, 2.932372213601952,   -0.878989907139204,  0.9889461053769882,
                          0.05059436270459135, -0.4637055391863658, -1.9269412164918454, 1.5182717665320122,
                          -0.9029015752783863, 0.3464318101573475};
  for (double v : first) EXPECT_EQ(s(), v);
  const auto x = draw(1, 1u << 20);
  EXPECT_EQ(x[7087], -3.852430836951111);  // the first tail variate (|x| > r = 3.654…): the slow path
  EXPECT_EQ(fnv_bits(x), 0x7b6005d91d8e048bu);
  EXPECT_EQ(fnv_bits(draw(20240601, 1u << 20, 4096)), 0x04b30ffe1c012913u);
}

TEST(NormalSource, FillIsOperatorCall) {
  // Chunk sizes that start and end inside a round of lanes and inside the operator() buffer.
  NormalSource a(42), b(42), c(43);
  bool differs = false;
  for (std::size_t n : {1u, 3u, 7u, 8u, 9u, 500u, 513u, 1024u, 4096u, 5u}) {
    std::vector<double> v(n);
    a.fill(v.data(), n, 2.5);
    for (double e : v) {
      const double want = b();
      EXPECT_EQ(e, 2.5 * want);
      differs |= want != c();
    }
  }
  EXPECT_TRUE(differs);
}

TEST(NormalSource, MomentsAreStandardNormal) { expect_normal_moments(draw(7, 4'000'000), 4.5); }

TEST(NormalSource, TailMass) {
  const auto x = draw(8, 4'000'000);
  // 3.6541528853610088 is the ziggurat's r: beyond it every variate comes from the tail algorithm.
  for (double t : {1.0, 2.0, 3.0, 3.6541528853610088, 4.0}) expect_tail_mass(x, t, 4.5);
}

TEST(NormalSource, Uncorrelated) {
  // Lags 1…7 are neighbouring lanes, 8 and 16 the same lane's next variates, 1000 the seam of the
  // fills in draw(), 512 the operator() buffer, 1024 and 2048 the simulators' noise blocks.
  const auto x = draw(9, 4'000'000);
  for (std::size_t lag : {1u, 2u, 3u, 7u, 8u, 9u, 16u, 64u, 512u, 1000u, 1024u, 2048u})
    expect_uncorrelated(x, lag, 4.5);
}

TEST(NormalSource, GoodnessOfFit) {
  const auto x = draw(10, 1'000'000);
  EXPECT_LT(anderson_darling(x), 6.0);  // 0.1 % upper quantile
  EXPECT_LT(kolmogorov_smirnov(x), 1.95);
}

TEST(NormalSource, SeedsGiveIndependentStreams) {
  // Neighbouring seeds, and the simulator's second stream (seed + 0x9E3779B97F4A7C15): uncorrelated.
  const auto a = draw(11, 1'000'000), b = draw(12, 1'000'000), c = draw(11 + 0x9E3779B97F4A7C15u, 1'000'000);
  double ab = 0, ac = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ab += a[i] * b[i], ac += a[i] * c[i];
  const double se = 1 / std::sqrt(static_cast<double>(a.size()));
  EXPECT_NEAR(ab / static_cast<double>(a.size()), 0.0, 4.5 * se);
  EXPECT_NEAR(ac / static_cast<double>(a.size()), 0.0, 4.5 * se);
}
