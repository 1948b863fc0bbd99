// isd/synth/weightings.h — the frequency weightings an output may be passed through
// (`output NAME = EXPR weight = W`, docs/weightings.md).
//
// The named weightings are those of ISO 2631-1:1997 (Wk, Wd, Wf, Wc, We, Wj), ISO 2631-2:2003 (Wm)
// and ISO 2631-4:2001 (Wb), with ISO 8041's band limits: W = K·Hh·Hl·Ht·Hs, ω = 2πf,
//   Hh = s²/(s² + ω1 s/Q1 + ω1²),  Hl = ω2²/(s² + ω2 s/Q2 + ω2²),  Q1 = Q2 = 1/√2,
//   Ht = (1 + s/ω3)/(1 + s/(Q4 ω4) + s²/ω4²),  Hs = (s² + ω5 s/Q5 + ω5²)/(s² + ω6 s/Q6 + ω6²).
// An infinite f3 leaves Ht's numerator 1; an infinite f4 leaves Ht out, an infinite f5 Hs.
#pragma once

#include <ginac/ginac.h>

#include <string>
#include <vector>

namespace isd::synth {

/// The parameters of one named weighting (frequencies in Hz; infinity where the standard has none).
struct Weighting {
  const char* name;
  double f1, f2, f3, f4, q4, f5, q5, f6, q6, k;
  const char* standard;  ///< where the parameters are defined, e.g. "ISO 2631-1:1997"
};

/// Wk Wd Wb Wc We Wf Wj Wm, in that order.
const std::vector<Weighting>& weightings();
/// Their names, in that order.
std::vector<std::string> weighting_names();
/// The weighting called `name`, or nullptr.
const Weighting* find_weighting(const std::string& name);

/// The factors of `w` that are present, each a rational function of `s` with exact rational
/// coefficients (the rounded values of 2πf and 1/Q), in the order Hh, Hl, Ht, Hs; K multiplies the
/// first. Their product is W(s); a realisation cascades them (docs/weightings.md).
std::vector<GiNaC::ex> weighting_sections(const Weighting& w, const GiNaC::symbol& s);

/// The exact rational nearest `x` within its double precision (a continued fraction stopped at a
/// relative error below 4e-16), so that a weighting's coefficients stay exact in the derivation.
GiNaC::numeric exact_rational(double x);

}  // namespace isd::synth
