// isd/synth/implicit.h — evaluating a derived model whose coupled inertance blocks take the M-form
// route (DerivedModel::implicit_blocks, docs/derivation.md "Two routes for M a = r").
//
// On that route the model's rhs, outputs, A, B, C, D and conditions are expressions in the
// parameters, the states, the inputs and, per implicit block, the stand-ins W = M⁻¹ (symbols
// `Minv[i,j]`, symmetric) and det M. Numbers for them come from M(p) evaluated at the parameter
// values and factorised numerically: that is all an evaluator of the derived expressions (the
// emitter's prepare(), `isd derive --numeric`, a run-time interpreter) has to add. For a model
// without implicit blocks every function here reduces to plain substitution and differentiation.
#pragma once

#include "isd/synth/derive.h"

#include <ginac/ginac.h>

#include <cstddef>
#include <map>
#include <vector>

namespace isd::synth {

/// `values` (parameter symbol → number) extended by the value of every stand-in of m's implicit
/// blocks: W = M⁻¹ and det M with M evaluated at `values`. Exact (rational arithmetic) when M's
/// entries evaluate to rational numbers, else in double precision (an LU with partial pivoting).
/// A singular M gives det = 0 and W's entries NaN, so its condition is what refuses the design.
/// Throws Error when an entry of M does not evaluate to a real number (a parameter not in values).
GiNaC::exmap implicit_values(const DerivedModel& m, const GiNaC::exmap& values);

/// The linearisation A, B, C, D of m at the parameter vector p (m.params order), row-major doubles:
/// the one numeric route for every analysis that needs the matrices of a model that is not
/// compiled. M-form blocks are evaluated by implicit_values() (an LU of M(p) in double precision),
/// then every entry of m.A … m.D is evaluated; the symbolic route's entries are evaluated alike.
/// Conditions are not checked (condition_failed() does). Throws Error as implicit_values() and
/// evaluate() do.
struct NumericLinearisation {
  size_t n = 0, nu = 0, ny = 0;    ///< states, inputs, outputs
  std::vector<double> A, B, C, D;  ///< n×n, n×nu, ny×n, ny×nu, row-major
};
NumericLinearisation numeric_linearisation(const DerivedModel& m, const std::vector<double>& p);

/// The index (0-based) of the first of m.conditions that is zero or not finite at p, or -1.
int condition_failed(const DerivedModel& m, const std::vector<double>& p);

/// Total derivatives by a parameter of expressions of m: ∂e/∂p plus, through every stand-in
/// W_ij of an implicit block, ∂e/∂W_ij · (∂M⁻¹/∂p)_ij with ∂M⁻¹/∂p = −W (∂M/∂p) W — exact, and
/// polynomial in W again. For a model without implicit blocks, e.diff(p) itself. Built once per
/// model (∂M/∂p is taken once per parameter); not thread-safe (GiNaC is not).
class ParameterDerivative {
 public:
  explicit ParameterDerivative(const DerivedModel& m);
  /// d e / d m.params[k].
  GiNaC::ex operator()(const GiNaC::ex& e, size_t k) const;

 private:
  struct StandIn {
    size_t block;
    unsigned row, col;
  };
  const DerivedModel& m_;
  std::map<GiNaC::ex, StandIn, GiNaC::ex_is_less> stand_in_;
  /// Per parameter, per block: the non-zero entries (row, col, ∂M_rc/∂p) of ∂M/∂p.
  struct Entry {
    unsigned row, col;
    GiNaC::ex value;
  };
  std::vector<std::vector<std::vector<Entry>>> dM_;
};

}  // namespace isd::synth
