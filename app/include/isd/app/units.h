// Units of a network's outputs, from what each output measures (docs/cli.md "Units").
#pragma once

#include "isd/synth/network.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace isd::cli {

/// Per output (file order): "m", "m/s", "m/s²", "N", or for a body's pitch or roll coordinate
/// "rad", "rad/s", "rad/s²" — when the output is a sum of observables of one unit with numeric
/// coefficients (acc(body), disp(a) − disp(b), 2*force(tyre)). Empty when the unit cannot be told
/// (a parameter in the expression, observables of different units).
std::vector<std::string> output_units(const synth::Network& net);

/// {output: unit or null}.
nlohmann::ordered_json units_json(const synth::Network& net);

/// `unit` squared per hertz, the unit of a one-sided PSD: "(m/s²)²/Hz", "m²/Hz", "N²/Hz"; empty for "".
std::string psd_unit(const std::string& unit);

}  // namespace isd::cli
