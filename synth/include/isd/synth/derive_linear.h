// isd/synth/derive_linear.h — derive() without the transfer functions (docs/search.md).
#pragma once

#include "isd/synth/derive.h"

namespace isd::synth {

/// derive() without its costliest step, the symbolic transfer functions: the returned model's
/// transfer_functions is empty, everything else (equations, outputs, A, B, C, D, conditions) is as
/// derive() gives it. For the structure search, which derives every candidate and needs only
/// A, B, C, D. Throws as derive().
DerivedModel derive_linear(const Network& net);
DerivedModel derive_linear(const Network& net, const DeriveOptions& options);

/// The transfer functions of `m` from its A, B, C, D (derive()'s H_k(s), into m.transfer_functions).
/// For a model whose matrices hold numbers (parameters substituted), the determinants are of
/// polynomials in s alone: seconds for the 14-state full car, where the symbolic ones take minutes.
void add_transfer_functions(DerivedModel& m);

}  // namespace isd::synth
