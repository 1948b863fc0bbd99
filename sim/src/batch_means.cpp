// Batch means: the 95 % confidence half-width of a simulated RMS (docs/analysis.md), and the
// Student t quantile it needs.
#include "isd/sim/analysis.h"

#include "analysis_internal.hpp"

#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace isd::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;

// A(t|ν) = P(|T| < t) written in θ = atan(t/√ν) (Abramowitz & Stegun 26.7.3, 26.7.4).
double student_two_sided(double theta, int nu) {
  const double s = std::sin(theta), c = std::cos(theta), c2 = c * c;
  if (nu % 2 == 0) {
    double term = 1.0, sum = 1.0;
    for (int k = 2; k <= nu - 2; k += 2) {
      term *= static_cast<double>(k - 1) / k * c2;
      sum += term;
    }
    return s * sum;
  }
  if (nu == 1) return 2.0 * theta / kPi;
  double term = c, sum = c;
  for (int k = 3; k <= nu - 2; k += 2) {
    term *= static_cast<double>(k - 1) / k * c2;
    sum += term;
  }
  return 2.0 / kPi * (theta + s * sum);
}
}  // namespace

double student_t_quantile(double prob, int dof) {
  if (dof < 1) throw std::invalid_argument("student_t_quantile: dof must be >= 1");
  if (!(prob > 0 && prob < 1)) throw std::invalid_argument("student_t_quantile: prob must be in (0, 1)");
  if (prob == 0.5) return 0.0;
  const double target = std::fabs(2.0 * prob - 1.0);
  double lo = 0.0, hi = kPi / 2;  // A is increasing in θ on [0, π/2)
  for (int it = 0; it < 200 && hi - lo > 1e-17; ++it) {
    const double mid = 0.5 * (lo + hi);
    (student_two_sided(mid, dof) < target ? lo : hi) = mid;
  }
  const double t = std::sqrt(static_cast<double>(dof)) * std::tan(0.5 * (lo + hi));
  return prob > 0.5 ? t : -t;
}

namespace detail {

/// RMS and batch-means 95 % half-width from per-batch sums of y². Batch b holds samples
/// [b·N/B, (b+1)·N/B). The mean squares m_b of the B batches are treated as independent (each batch
/// spans many correlation times), so the half-width on the mean square is t₀.₉₇₅,B−1 · s_m / √B and
/// on the RMS, by the delta method, that divided by 2·RMS.
void finish_rms(const double* bsum, std::uint64_t N, int B, double tq, double& rms, double& ci) {
  double total = 0, mean_b = 0;
  for (int b = 0; b < B; ++b) {
    const std::uint64_t lo = N * static_cast<std::uint64_t>(b) / static_cast<std::uint64_t>(B);
    const std::uint64_t hi = N * static_cast<std::uint64_t>(b + 1) / static_cast<std::uint64_t>(B);
    total += bsum[b];
    mean_b += bsum[b] / static_cast<double>(hi - lo);
  }
  mean_b /= B;
  double ss = 0;
  for (int b = 0; b < B; ++b) {
    const std::uint64_t lo = N * static_cast<std::uint64_t>(b) / static_cast<std::uint64_t>(B);
    const std::uint64_t hi = N * static_cast<std::uint64_t>(b + 1) / static_cast<std::uint64_t>(B);
    const double d = bsum[b] / static_cast<double>(hi - lo) - mean_b;
    ss += d * d;
  }
  rms = std::sqrt(total / static_cast<double>(N));
  const double hw_ms = tq * std::sqrt(ss / (B - 1)) / std::sqrt(static_cast<double>(B));
  ci = rms > 0 ? hw_ms / (2.0 * rms) : 0.0;
}

}  // namespace detail
}  // namespace isd::sim
