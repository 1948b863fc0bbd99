// Private to isd_synth: the steps of derive() that live in files of their own. Not installed.
#pragma once

#include "isd/synth/derive.h"

#include <algorithm>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace isd::synth::detail {

/// True when `e` contains none of the symbols in `syms`.
inline bool free_of(const GiNaC::ex& e, const std::vector<GiNaC::symbol>& syms) {
  if (syms.size() <= 4) return std::none_of(syms.begin(), syms.end(), [&](const GiNaC::symbol& s) { return e.has(s); });
  // One walk over e instead of one per symbol (hundreds of states in a large model).
  for (GiNaC::const_preorder_iterator it = e.preorder_begin(); it != e.preorder_end(); ++it)
    if (GiNaC::is_a<GiNaC::symbol>(*it) &&
        std::any_of(syms.begin(), syms.end(), [&](const GiNaC::symbol& s) { return it->is_equal(s); }))
      return false;
  return true;
}

/// A displacement as Σ w_j·x_j over independent nodes j (indices into a node list), sorted by j,
/// without zero weights. An independent node i is {(i, 1)}.
using Weights = std::vector<std::pair<size_t, GiNaC::ex>>;

/// How levers make nodes dependent (levers.cpp, docs/derivation.md "Levers").
struct LeverCoordinates {
  std::vector<int> lever_of;     ///< per node: the lever that makes it dependent, −1 if independent
  std::vector<bool> point;       ///< per node: a body's point (dependent on the body's coordinates)
  std::vector<Weights> weights;  ///< per node: its displacement over the independent nodes
};

/// Makes every point of a body in `nodes` dependent on its body's coordinates, chooses one dependent
/// node per lever of `net` (C, else D, A, B: the first not in `keep`, not a point and not dependent
/// yet) and resolves chains of levers. `nodes` must hold every node the levers name.
/// Throws Error at the lever for a cycle of levers or a lever all of whose nodes are taken.
LeverCoordinates lever_coordinates(const Network& net, const std::vector<std::string>& nodes,
                                   const std::set<std::string>& keep);

/// a − b.
Weights difference(const Weights& a, const Weights& b);

/// normal(e), in a form equal in value; for an expression of more than a few dozen symbols whose
/// denominator is a monomial (a sum of 10⁴ parameters over a mass) without GiNaC's gcd, whose cost
/// grows with the square of the number of symbols (fast_normal.cpp). Other expressions: e.normal().
GiNaC::ex cheap_normal(const GiNaC::ex& e);

/// Fills m.input_order, m.output_input_order, m.nonlinear and the linearisation A, B, C, D at
/// x = 0, u = 0 from m.rhs and m.outputs (linearise.cpp).
void linearise(DerivedModel& m);
/// linearise() for a model with implicit blocks: the same matrices and flags, term by term.
void linearise_sparse(DerivedModel& m);

/// Fills m.transfer_functions, H_k(s) = Y_k(s)/Q(s), from the linearisation (linearise.cpp).
void transfer_functions(DerivedModel& m);

}  // namespace isd::synth::detail
