// Private to isd_synth: the steps of derive() that live in files of their own. Not installed.
#pragma once

#include "isd/synth/derive.h"

#include <algorithm>
#include <vector>

namespace isd::synth::detail {

/// True when `e` contains none of the symbols in `syms`.
inline bool free_of(const GiNaC::ex& e, const std::vector<GiNaC::symbol>& syms) {
  return std::none_of(syms.begin(), syms.end(), [&](const GiNaC::symbol& s) { return e.has(s); });
}

/// Fills m.input_order, m.output_input_order, m.nonlinear and the linearisation A, B, C, D at
/// x = 0, u = 0 from m.rhs and m.outputs (linearise.cpp).
void linearise(DerivedModel& m);

/// Fills m.transfer_functions, H_k(s) = Y_k(s)/Q(s), from the linearisation (linearise.cpp).
void transfer_functions(DerivedModel& m);

}  // namespace isd::synth::detail
