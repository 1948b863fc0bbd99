// check_realisation(): the one check of a realisation against Y (isd/realise/synthesis.h), for the
// closed-form methods and the structure search alike.
#include "isd/realise/synthesis.h"

#include <algorithm>
#include <complex>

namespace isd::realise {

RealisationCheck check_realisation(const Realisation& r, const GiNaC::ex& y, const GiNaC::symbol& s) {
  const GiNaC::ex got = realisation_admittance(r, s);
  RealisationCheck c;
  if ((got - y).normal().is_zero()) {
    c.symbolic = true;
    return c;
  }
  // Points off the axes and on both of them, from 0.05 to 10 in modulus: no pole or zero of a
  // realisable Y (left half plane or imaginary axis) sits on all of them.
  static const std::complex<double> points[RealisationCheck::points] = {
      {0.3, 0.7}, {1.1, -0.4}, {0.05, 2.5}, {3.0, 1.0}, {0.0, 1.7}, {0.7, 0.0}, {10.0, 5.0}, {0.2, 0.2}};
  double worst = 0, scale = 0;
  for (const auto& pt : points) {
    const GiNaC::ex at = pt.real() + pt.imag() * GiNaC::I;
    const GiNaC::ex g = GiNaC::evalf(got.subs(s == at)), w = GiNaC::evalf(y.subs(s == at));
    worst = std::max(worst, GiNaC::ex_to<GiNaC::numeric>(GiNaC::abs(g - w).evalf()).to_double());
    scale = std::max(scale, GiNaC::ex_to<GiNaC::numeric>(GiNaC::abs(w).evalf()).to_double());
  }
  c.relative_error = worst / std::max(scale, 1e-300);
  return c;
}

}  // namespace isd::realise
