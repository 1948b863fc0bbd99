// Statistics of a sequence that should be i.i.d. N(0, 1), each beside its standard error, for the
// NormalSource tests (test_normal.cpp, and the 10^8-variate slow_normal_tails.cpp).
#pragma once

#include "isd/sim/road.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace isd::sim::test {

/// n variates of NormalSource(seed), drawn with fill in blocks of `block` (not a multiple of the
/// lane count, so that the statistics below also see the seams between fills).
inline std::vector<double> draw(std::uint64_t seed, std::size_t n, std::size_t block = 1000) {
  std::vector<double> x(n);
  NormalSource src(seed);
  for (std::size_t i = 0; i < n; i += block) src.fill(x.data() + i, std::min(block, n - i));
  return x;
}

/// Mean, variance, skewness and excess kurtosis, each within z standard errors of N(0, 1)'s
/// (SE of the k-th sample moment of a normal: √(var x^k / n), var x = 2 for the variance, 15 for
/// the third moment, 96 for the fourth).
inline void expect_normal_moments(const std::vector<double>& x, double z) {
  const double n = static_cast<double>(x.size());
  double s1 = 0, s2 = 0, s3 = 0, s4 = 0;
  for (double v : x) {
    const double v2 = v * v;
    s1 += v, s2 += v2, s3 += v2 * v, s4 += v2 * v2;
  }
  s1 /= n, s2 /= n, s3 /= n, s4 /= n;
  EXPECT_NEAR(s1, 0.0, z * std::sqrt(1 / n)) << "mean";
  EXPECT_NEAR(s2, 1.0, z * std::sqrt(2 / n)) << "variance";
  EXPECT_NEAR(s3, 0.0, z * std::sqrt(15 / n)) << "third moment (skewness)";
  EXPECT_NEAR(s4 - 3.0, 0.0, z * std::sqrt(96 / n)) << "fourth moment (kurtosis)";
}

/// The count beyond ±t·σ against its binomial mean n·p, p = erfc(t/√2), within z binomial SEs.
inline void expect_tail_mass(const std::vector<double>& x, double t, double z) {
  const double n = static_cast<double>(x.size()), p = std::erfc(t / std::sqrt(2.0));
  const auto beyond =
      static_cast<double>(std::count_if(x.begin(), x.end(), [t](double v) { return std::fabs(v) > t; }));
  EXPECT_NEAR(beyond, n * p, z * std::sqrt(n * p * (1 - p))) << "variates beyond " << t << " sigma";
}

/// Sample autocorrelation of x (and of x² − 1, which sees dependence a linear correlation cannot)
/// at `lag`, within z·(1/√n), its standard error under independence.
inline void expect_uncorrelated(const std::vector<double>& x, std::size_t lag, double z) {
  const std::size_t m = x.size() - lag;
  double c = 0, c2 = 0, v = 0, v2 = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const double a = x[i] * x[i] - 1, b = x[i + lag] * x[i + lag] - 1;
    c += x[i] * x[i + lag], v += x[i] * x[i];
    c2 += a * b, v2 += a * a;
  }
  const double se = 1 / std::sqrt(static_cast<double>(m));
  EXPECT_NEAR(c / v, 0.0, z * se) << "autocorrelation at lag " << lag;
  EXPECT_NEAR(c2 / v2, 0.0, z * se) << "autocorrelation of x^2 at lag " << lag;
}

inline double normal_cdf(double v) { return 0.5 * std::erfc(-v / std::sqrt(2.0)); }

/// Anderson–Darling A² of x against N(0, 1) (a fully specified law: case 0, no estimated
/// parameters); the upper quantiles are 2.492 (5 %), 3.857 (1 %), 6.0 (0.1 %).
inline double anderson_darling(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  const std::size_t n = x.size();
  double s = 0;
  for (std::size_t i = 0; i < n; ++i) {
    // log Φ(x_i) + log(1 − Φ(x_{n−1−i})), with 1 − Φ(v) = Φ(−v) for accuracy in the upper tail.
    const double lo = normal_cdf(x[i]), hi = normal_cdf(-x[n - 1 - i]);
    s += static_cast<double>(2 * i + 1) * (std::log(lo) + std::log(hi));
  }
  return -static_cast<double>(n) - s / static_cast<double>(n);
}

/// Kolmogorov–Smirnov √n·D of x against N(0, 1); the 0.1 % quantile of its limit law is 1.95.
inline double kolmogorov_smirnov(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double f = normal_cdf(x[i]);
    d = std::max({d, f - static_cast<double>(i) / n, static_cast<double>(i + 1) / n - f});
  }
  return std::sqrt(n) * d;
}

}  // namespace isd::sim::test
