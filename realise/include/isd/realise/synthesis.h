// isd/realise/synthesis.h — realise a positive-real admittance Y(s) = F/v as a one-port of springs
// (k/s), dampers (c), inerters (b·s) and, for Brune, levers (docs/synthesis.md).
//
// The force–current analogy maps springs to inductors (k = 1/L), dampers to resistors (c = 1/R) and
// inerters to capacitors (b = C), so the classical electrical methods apply one for one:
//   foster1          partial fractions of the impedance Z = 1/Y: a series chain of parallel pairs
//   foster2          partial fractions of Y: parallel branches of series pairs
//   cauer1 / cauer2  continued fractions about s = ∞ / s = 0: a ladder
//   series-parallel  the reductions (poles at 0, ∞ and on the imaginary axis, the minimum of the real
//                    part when it is attained at ω = 0, ∞ or a zero of Y) applied to Y and 1/Y in turn;
//                    for a regular biquadratic at most two reactive elements (Jiang & Smith 2011)
//   bott-duffin      the reductions, and on a minimum function Richards' transformation (no levers)
//   brune            the reductions, and on a minimum function the Brune cycle (a lever)
//   auto             the realisation with the fewest elements and no lever among the methods above,
//                    and, for degree ≤ 3, the structure search (isd/realise/series_parallel.h) when it
//                    needs fewer elements still
// Foster and Cauer apply to admittances of one kind of energy storage or lossless ones; bott-duffin to
// every positive-real biquadratic and to every positive-real Y whose quantities (ω² of a zero of
// Re Y, Richards' k) are rational; brune likewise, with a lever — the covered cases are in
// docs/synthesis.md. Element values are exact (GiNaC numbers, square roots where
// a pole is irrational) and every one is positive; every result is checked against Y before it is
// returned.
#pragma once

#include "isd/synth/network.h"

#include <ginac/ginac.h>

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace isd::realise {

enum class SynthesisMethod { Auto, Foster1, Foster2, Cauer1, Cauer2, SeriesParallel, BottDuffin, Brune };
/// "auto", "foster1", "foster2", "cauer1", "cauer2", "series-parallel", "bott-duffin", "brune".
const char* synthesis_method_name(SynthesisMethod m);
std::optional<SynthesisMethod> synthesis_method_from_name(const std::string& name);

/// Y is not positive real (the message holds pr-check's reasons), or Y = 0: bad input.
class NotRealisable : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};
/// The method asked for does not apply to this Y (the message says why).
class MethodDoesNotApply : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One element of a realisation. kind is "spring" (value k), "damper" (c), "inerter" (b) or "lever"
/// (value the ratio n: x(c) − x(d) = n·(x(a) − x(b))).
struct SynthElement {
  std::string kind, name;
  GiNaC::ex value;  ///< exact: a rational, or an algebraic number with square roots
  std::string a, b;
  std::string c, d;  ///< lever only
};

struct Realisation {
  std::string method;  ///< the method that produced it ("foster2", …; never "auto")
  std::string why;     ///< with auto: which methods applied and why this one; else a note on the method
  std::string port_a = "a", port_b = "b";
  std::vector<SynthElement> elements;
  std::vector<std::string> notes;  ///< e.g. "a lever is needed", the Brune cycle values
  /// How the result was checked against Y (check_realisation()): "symbolic" ((Y_out − Y).normal() = 0),
  /// or "numeric (…)" at 8 points when GiNaC cannot simplify the square roots or the values are floating.
  std::string check = "symbolic";
  /// When the structure search found it: the structure (structure_text(), e.g. "k ∥ (c — b)"); else empty.
  std::string structure;
  bool exact_values = true;       ///< false: floating values of a numerical fit (the structure search)
  double max_relative_error = 0;  ///< floating values: the largest relative error of Y's normalised coefficients
  int count(const std::string& kind) const;
};

/// The largest degree (of numerator or denominator) synthesize() takes.
constexpr int kMaxSynthesisDegree = 12;

/// What synthesize() may do beyond the closed-form methods.
struct SynthesisOptions {
  /// auto and series-parallel on Y of degree ≤ 3: the structure search's budget of elements (1 … 6;
  /// `isd synthesize --max-elements`). 0: the closed-form methods only.
  int max_elements = 5;
};

/// Realises Y (rational in s, rational coefficients) by method m: the one entry point, and what
/// `isd synthesize` and Python's isd.synthesize print. For auto and series-parallel on Y of degree
/// ≤ 3 the structure search runs as well, with at most one element fewer than the closed-form
/// result (a tie goes to the closed form), and wins when it finds a realisation; its `why` says so.
/// Throws NotRealisable (not positive real, or Y = 0), MethodDoesNotApply (the method's reason),
/// std::invalid_argument (not a rational function with numeric coefficients, of degree above
/// kMaxSynthesisDegree, or max_elements outside 0 … 6).
Realisation synthesize(const GiNaC::ex& y, const GiNaC::symbol& s, SynthesisMethod m,
                       const SynthesisOptions& options = {});

/// The port admittance of a realisation by nodal analysis of its own (levers included, as ideal
/// transformers), independent of synth::admittance(): what check_realisation() compares with Y.
GiNaC::ex realisation_admittance(const Realisation& r, const GiNaC::symbol& s);

/// The one check of a realisation against Y, applied to every result of synthesize() and of the
/// structure search: its admittance (realisation_admittance()) minus Y normalises to zero
/// (`symbolic`), or else the largest |Y_r(p) − Y(p)| over 8 fixed complex points p, relative to the
/// largest |Y(p)| there (scale-free, and defined when Y vanishes at one of them).
struct RealisationCheck {
  bool symbolic = false;
  double relative_error = 0;  ///< 0 when symbolic
  static constexpr int points = 8;
};
RealisationCheck check_realisation(const Realisation& r, const GiNaC::ex& y, const GiNaC::symbol& s);

/// The in-memory network of a lever-free realisation (no road, no masses): synth::admittance(net,
/// port_a, port_b, s) of it gives back Y. Throws std::invalid_argument for a realisation with a lever.
synth::Network realisation_network(const Realisation& r);

/// The one-port network file of a realisation: comments, `network NAME`, `port A B`, one statement
/// an element, values as exact numbers (e.g. `1/2`, `sqrt(5)/2`).
std::string realisation_text(const Realisation& r, const std::string& network_name, const std::string& y_text);

/// An exact value as the network format writes it ("16/19", "1/2*sqrt(5)+3/2").
std::string value_text(const GiNaC::ex& v);

}  // namespace isd::realise
