// The input of an H∞ norm named on the command line or in Python (cmd_hinf.cpp).
#pragma once

#include "isd/app/common.h"

#include <string>

namespace isd::cli {

/// The input channel for `--from NAME` (sim::hinf's index; −1: the network's only input). A one-road
/// network's road is named by its track, its node or `road`; empty means the only input. A name
/// that is no input, or none when there are several, is a UsageError listing the inputs.
int hinf_input_index(const Loaded& l, const std::string& from);

}  // namespace isd::cli
