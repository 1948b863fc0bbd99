// isd/codegen/interpreted.h — a derived model as an `isd_model` table without a compiler
// (docs/codegen.md, "Linear answers without a compiler").
//
// The covariance RMS, frequency responses, modes, H∞ norms and the optimiser's covariance
// objectives need only the linearisation A, B, C, D (with its parameter derivatives), the input
// maps (delays, force intensities) and, for a nonlinear network, f and h at a few points. None of
// that needs generated code: this table evaluates the derived expressions on synth::Tape
// programs. prepare() evaluates the admissibility conditions and A, B, C, D into the cache,
// linear() copies them, linear_p() and the Jacobians are the tapes' forward-mode derivatives,
// rhs()/outputs() are A·x + B·u and C·x + D·u for a linear network and the tapes of f and h for a
// nonlinear one. It has no fused road kernels (simulation compiles: `load_network` without
// LoadOptions::interpret).
//
// The parameter vector is the network's own, so names, --set and results are those of the
// compiled table. A C function pointer carries no context, so prepare(), road_delays() and
// force_intensities() come from a fixed set of slots (one function per slot); every other
// function finds its model through the slot number that prepare() writes into cache[0].
#pragma once

#include "isd/model.hpp"
#include "isd/synth/derive.h"

namespace isd::codegen {

/// How many interpreted models may be alive at once (the slots).
inline constexpr int kInterpretedSlots = 64;

/// The interpreted table of `dm` (origin "interpreted"). The Model keeps the tapes alive; copies
/// share them. Throws std::invalid_argument when an expression has no numeric form (the message
/// says which) or when all kInterpretedSlots slots are taken; the caller then compiles instead.
/// Not thread-safe with other GiNaC work (it differentiates dm's expressions); the returned model
/// is, like a compiled one.
isd::Model interpreted_model(const isd::synth::DerivedModel& dm);

}  // namespace isd::codegen
