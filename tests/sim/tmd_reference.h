// The independent reference of the H∞ tests (issue #31): the tuned-mass-damper network of
// tests/networks/tmd_force.isd written out by hand, its transfers from the force by complex
// arithmetic, their suprema by a dense logarithmic scan refined by golden-section search around
// every local maximum of the scan, and the exact minimax-optimal absorber by nested golden-section
// searches over (f, z) on that scanned norm. No Hamiltonian, no code of isd_sim.
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <utility>

namespace isd::test {

struct Tmd {
  double m1 = 1, k1 = 1, mu = 0.05, f = 0.95, z = 0.12, kr = 1e-9;
};

enum class TmdOutput { X1, A1, REL };

/// The output per unit force at ω (rad/s).
inline std::complex<double> tmd_response(const Tmd& t, TmdOutput out, double w) {
  using cd = std::complex<double>;
  const double m2 = t.mu * t.m1, w1 = std::sqrt(t.k1 / t.m1);
  const double k2 = m2 * (t.f * w1) * (t.f * w1), c2 = 2 * t.z * m2 * t.f * w1;
  const cd jw(0, w);
  const cd a11 = -w * w * t.m1 + t.k1 + t.kr + k2 + jw * c2, a12 = -(k2 + jw * c2), a22 = -w * w * m2 + k2 + jw * c2;
  const cd det = a11 * a22 - a12 * a12;
  const cd x1 = a22 / det, x2 = -a12 / det;
  switch (out) {
    case TmdOutput::X1:
      return x1;
    case TmdOutput::A1:
      return -w * w * x1;
    case TmdOutput::REL:
      return x2 - x1;
  }
  return 0;
}

/// The maximum of g on [a, b] by golden-section search to a relative bracket of 1e-12.
inline std::pair<double, double> golden_max(const std::function<double(double)>& g, double a, double b) {
  const double r = 0.5 * (std::sqrt(5.0) - 1);
  double c = b - r * (b - a), d = a + r * (b - a), gc = g(c), gd = g(d);
  while (b - a > 1e-12 * b) {
    if (gc > gd) {
      b = d, d = c, gd = gc, c = b - r * (b - a), gc = g(c);
    } else {
      a = c, c = d, gc = gd, d = a + r * (b - a), gd = g(d);
    }
  }
  const double w = 0.5 * (a + b);
  return {w, g(w)};
}

/// sup_ω |G(jω)| and its ω for a transfer g: `points` log-spaced samples on [lo, hi] rad/s, then
/// golden-section search between the neighbours of every sampled local maximum.
inline std::pair<double, double> scan_norm(const std::function<double(double)>& g, double lo = 1e-3, double hi = 1e3,
                                           int points = 20000) {
  std::vector<double> w(static_cast<size_t>(points)), v(w.size());
  for (int i = 0; i < points; ++i) {
    w[static_cast<size_t>(i)] = lo * std::pow(hi / lo, double(i) / (points - 1));
    v[static_cast<size_t>(i)] = g(w[static_cast<size_t>(i)]);
  }
  std::pair<double, double> best{0.0, g(0.0)};  // a static peak (ω = 0) lies below every grid
  if (v[0] > best.second) best = {w[0], v[0]};
  if (v.back() > best.second) best = {w.back(), v.back()};
  for (size_t i = 1; i + 1 < w.size(); ++i)
    if (v[i] >= v[i - 1] && v[i] >= v[i + 1]) {
      const auto p = golden_max(g, w[i - 1], w[i + 1]);
      if (p.second > best.second) best = p;
    }
  return best;
}

inline double tmd_scan_norm(const Tmd& t, TmdOutput out, double* omega = nullptr, int points = 20000, double lo = 1e-3,
                            double hi = 1e3) {
  const auto p = scan_norm([&](double w) { return std::abs(tmd_response(t, out, w)); }, lo, hi, points);
  if (omega) *omega = p.first;
  return p.second;
}

/// The minimum over z ∈ [zlo, zhi] of g(z) by golden-section search (g unimodal).
inline std::pair<double, double> golden_min(const std::function<double(double)>& g, double a, double b, double tol) {
  const auto p = golden_max([&](double x) { return -g(x); }, a, b);
  (void)tol;
  return {p.first, -p.second};
}

/// The exact minimax absorber: (f, z) minimising sup_ω |X1/F| (nested golden-section searches:
/// for each f the best z, then the best f), the norm at it in `norm`.
inline std::pair<double, double> tmd_minimax(double mu, double* norm = nullptr) {
  Tmd t;
  t.mu = mu;
  const double f_dh = 1 / (1 + mu), z_dh = std::sqrt(3 * mu / (8 * std::pow(1 + mu, 3)));
  auto h = [&](double f, double z) {
    Tmd s = t;
    s.f = f, s.z = z;
    // The peaks lie near the primary's 1 rad/s: a fine scan of [0.5, 2] suffices.
    return tmd_scan_norm(s, TmdOutput::X1, nullptr, 400, 0.5, 2.0);
  };
  double z_best = z_dh;
  auto inner = [&](double f) {
    const auto p = golden_min([&](double z) { return h(f, z); }, 0.5 * z_dh, 2 * z_dh, 1e-12);
    z_best = p.first;
    return p.second;
  };
  const auto pf = golden_min(inner, 0.9 * f_dh, 1.1 * f_dh, 1e-12);
  inner(pf.first);
  if (norm) *norm = pf.second;
  return {pf.first, z_best};
}

}  // namespace isd::test
