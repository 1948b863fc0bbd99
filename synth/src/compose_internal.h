// synth/src/compose_internal.h — what the network reader and the composition share (internal).
#pragma once

#include "isd/synth/network.h"

#include <string>

namespace isd::synth::detail {

/// The comparison key of a file in a chain of `use` (a cycle is the same key twice).
std::string canonical_path(const std::string& file);

}  // namespace isd::synth::detail
