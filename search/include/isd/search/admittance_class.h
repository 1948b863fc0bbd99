// isd/search/admittance_class.h — optimisation over an admittance class (`isd optimize --slot NAME
// --class biquadratic|bicubic`, docs/search.md "Optimising over an admittance class").
//
// The slot becomes one admittance element Y(s) = N(s)/D(s), N and D of degree ≤ 2 (biquadratic) or
// ≤ 3 (bicubic) with non-negative coefficients, and the coefficients are optimised for the host's
// design problem subject to Y being positive real. The class is searched face by face: a face fixes
// which coefficients are non-zero (the closure of the class is the union of its faces, so a layout
// whose admittance has zero coefficients — k ∥ c ∥ b has D = s — is a face of its own, not a limit),
// and the lowest non-zero denominator coefficient is 1 (Y is unchanged by scaling N and D together).
// Each face is derived once (synth, GiNaC) and scored through numeric_linear_model() — no compile —
// with positive-realness as an admissibility condition of the model.
#pragma once

#include "isd/model.hpp"
#include "isd/optim/optimize.h"
#include "isd/realise/structures.h"
#include "isd/sim/road.h"
#include "isd/synth/network.h"

#include <ginac/ginac.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace isd::search {

enum class AdmittanceClass { Biquadratic, Bicubic };
std::optional<AdmittanceClass> admittance_class_from_name(const std::string& name);
std::string to_string(AdmittanceClass c);
int class_degree(AdmittanceClass c);  ///< 2 or 3

/// Which coefficients of N and D are non-zero (powers of s, ascending). `normalised` is the lowest
/// power of D, whose coefficient is 1.
struct ClassFace {
  std::vector<int> numerator, denominator;
  int normalised() const { return denominator.front(); }
  size_t free_coefficients() const { return numerator.size() + denominator.size() - 1; }
  std::string text() const;  ///< e.g. "(n2*s^2+n1*s+n0)/(d2*s^2+s)"
};

/// The faces of a class that can hold a positive-real Y not already held by a smaller face: the
/// degrees and the lowest powers of N and D differ by at most one (a positive-real function has at
/// most a simple pole or zero at 0 and at ∞) and N, D share no factor s. Fewest coefficients first.
std::vector<ClassFace> class_faces(AdmittanceClass c);

/// Whether Y = N/D (ascending coefficients, non-negative, N and D of degree ≤ 3) is positive real,
/// decided in double precision: N + D strictly Hurwitz (Routh, degree ≤ 3) and
/// A(x) = Re N(jω)·D(−jω) ≥ 0 for all x = ω² ≥ 0 (A has degree ≤ 3 in x: its minimum over x ≥ 0 is at
/// x = 0 or at a root of the quadratic A′, so it is found exactly up to rounding, not by sampling).
/// For a biquadratic this is (√(n2 d0) − √(n0 d2))² ≤ n1 d1. `min_real_part` gets min A(x).
bool positive_real_numeric(const std::vector<double>& n, const std::vector<double>& d, double* min_real_part = nullptr);

struct ClassOptions {
  realise::KindBounds bounds;  ///< element kinds' ranges: the coefficient ranges derive from them (docs/search.md)
  double time_lo_s = 1e-3, time_hi_s = 10;  ///< range of a denominator time constant
  sim::RoadSpec road;
  optim::GaOptions ga;
  bool refine = true;
  unsigned starts = 2;  ///< GA + refinement runs per face (seeds ga.seed, ga.seed + 1, …), best kept
  optim::RefineOptions refine_options;
  /// Fills the objectives, constraints, outputs and baseline of a face's problem (as enumerate's).
  std::function<void(const Model& model, optim::DesignProblem& problem)> problem;
  std::function<void(size_t done, size_t total)> progress;
};

struct ClassResult {
  AdmittanceClass cls = AdmittanceClass::Biquadratic;
  ClassFace face;                   ///< of the optimum
  std::vector<double> numerator;    ///< ascending coefficients of the optimum (degree + 1 each)
  std::vector<double> denominator;  ///< (zeros outside the face; the normalised one is 1)
  GiNaC::symbol laplace{"s"};       ///< the s of `admittance`
  GiNaC::ex admittance;             ///< exact rational Y of the optimum, checked positive real exactly
  std::string admittance_text;      ///< realise::rational_string of it
  std::string note;                 ///< how the exact Y was obtained from the floating optimum
  optim::OptimizeResult result;     ///< of the best face; best = the coefficients SLOT.n0 … SLOT.d3
  size_t faces = 0, faces_feasible = 0;
};

/// Optimises the slot `slot` of `host` (its other parameters fixed at their values) over the class.
/// The returned Y is rounded to 12 significant digits; if that is not exactly positive real (the
/// optimum lies on the boundary), N is moved towards D by the smallest of 1e-12, 1e-11, … (relative)
/// that makes it so (note says so). Throws std::invalid_argument for an unknown slot or a nonlinear
/// host, std::runtime_error when no face has an admissible design.
ClassResult optimize_class(const synth::Network& host, const std::string& slot, AdmittanceClass cls,
                           const ClassOptions& options);

/// The one-port file of a face with the coefficients given as log10 parameters (SLOT.lg_n0 …).
std::string face_network_text(const ClassFace& face, const std::vector<double>& lg_values,
                              const std::vector<double>& lg_lo, const std::vector<double>& lg_hi);

}  // namespace isd::search
