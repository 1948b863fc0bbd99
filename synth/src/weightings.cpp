// synth/src/weightings.cpp — the named frequency weightings (isd/synth/weightings.h).
#include "isd/synth/weightings.h"

#include <cmath>
#include <limits>

namespace isd::synth {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
}  // namespace

// ISO 2631-1:1997 Annex A (Wk, Wd, Wf, Wc, We, Wj), ISO 2631-4:2001 (Wb) and ISO 2631-2:2003 (Wm),
// as collected in ISO 8041 with K: f1 f2 f3 f4 Q4 f5 Q5 f6 Q6 K.
const std::vector<Weighting>& weightings() {
  static const std::vector<Weighting> w = {
      {"Wk", 0.4, 100, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1, "ISO 2631-1:1997"},
      {"Wd", 0.4, 100, 2, 2, 0.63, kInf, 0, kInf, 0, 1, "ISO 2631-1:1997"},
      {"Wb", 0.4, 100, 16, 16, 0.55, 2.5, 0.9, 4, 0.95, 1.024, "ISO 2631-4:2001"},
      {"Wc", 0.4, 100, 8, 8, 0.63, kInf, 0, kInf, 0, 1, "ISO 2631-1:1997"},
      {"We", 0.4, 100, 1, 1, 0.63, kInf, 0, kInf, 0, 1, "ISO 2631-1:1997"},
      {"Wf", 0.08, 0.63, kInf, 0.25, 0.86, 0.0625, 0.8, 0.1, 0.8, 1, "ISO 2631-1:1997"},
      {"Wj", 0.4, 100, kInf, kInf, 0, 3.75, 0.91, 5.32, 0.91, 1, "ISO 2631-1:1997"},
      {"Wm", 0.7943, 100, 5.684, 5.684, 0.5, kInf, 0, kInf, 0, 1, "ISO 2631-2:2003"},
  };
  return w;
}

std::vector<std::string> weighting_names() {
  std::vector<std::string> names;
  for (const Weighting& w : weightings()) names.emplace_back(w.name);
  return names;
}

const Weighting* find_weighting(const std::string& name) {
  for (const Weighting& w : weightings())
    if (name == w.name) return &w;
  return nullptr;
}

GiNaC::numeric exact_rational(double x) {
  if (x == 0 || !std::isfinite(x)) return 0;
  const bool negative = x < 0;
  const double target = std::fabs(x);
  // Convergents h/k of the continued fraction of |x|, exact in GiNaC's integers.
  GiNaC::numeric h0 = 1, h1 = 0, k0 = 0, k1 = 1;
  double r = target;
  GiNaC::numeric best = 0;
  for (int i = 0; i < 64; ++i) {
    const double a = std::floor(r);
    const GiNaC::numeric an(static_cast<long>(a));
    const GiNaC::numeric h = an * h0 + h1, k = an * k0 + k1;
    h1 = h0, h0 = h, k1 = k0, k0 = k;
    best = h / k;
    if (std::fabs(best.to_double() - target) <= 4e-16 * target || r - a < 1e-300) break;
    r = 1.0 / (r - a);
    if (!std::isfinite(r) || r > 1e15) break;
  }
  return negative ? -best : best;
}

std::vector<GiNaC::ex> weighting_sections(const Weighting& w, const GiNaC::symbol& s) {
  const auto omega = [](double f) { return exact_rational(2 * kPi * f); };
  const GiNaC::numeric root2 = exact_rational(std::sqrt(2.0));  // 1/Q1 = 1/Q2 = √2
  std::vector<GiNaC::ex> out;
  const GiNaC::numeric w1 = omega(w.f1), w2 = omega(w.f2);
  out.push_back(exact_rational(w.k) * GiNaC::pow(s, 2) / (GiNaC::pow(s, 2) + root2 * w1 * s + w1 * w1));
  out.push_back(w2 * w2 / (GiNaC::pow(s, 2) + root2 * w2 * s + w2 * w2));
  if (std::isfinite(w.f4)) {
    const GiNaC::numeric w4 = omega(w.f4), q4 = exact_rational(w.q4);
    // (1 + s/ω3)/(1 + s/(Q4ω4) + s²/ω4²) = ω4²(1 + s/ω3)/(s² + ω4 s/Q4 + ω4²)
    const GiNaC::ex top = std::isfinite(w.f3) ? 1 + s / omega(w.f3) : GiNaC::ex(1);
    out.push_back(w4 * w4 * top / (GiNaC::pow(s, 2) + w4 / q4 * s + w4 * w4));
  }
  if (std::isfinite(w.f5)) {
    const GiNaC::numeric w5 = omega(w.f5), w6 = omega(w.f6);
    const GiNaC::numeric q5 = exact_rational(w.q5), q6 = exact_rational(w.q6);
    out.push_back((GiNaC::pow(s, 2) + w5 / q5 * s + w5 * w5) / (GiNaC::pow(s, 2) + w6 / q6 * s + w6 * w6));
  }
  return out;
}

}  // namespace isd::synth
