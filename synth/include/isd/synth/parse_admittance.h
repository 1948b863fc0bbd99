// isd/synth/parse_admittance.h — the text of an admittance Y(s) = F/v (`--admittance EXPR`) as an
// exact rational function of s, read by the expression reader of network files (the realisation of
// such a Y is isd/realise/, docs/synthesis.md).
#pragma once

#include <ginac/ginac.h>

#include <string>
#include <utility>
#include <vector>

namespace isd::synth {

/// Parses `--admittance EXPR`: arithmetic over numbers, `s` and the names given values in `sets`
/// (NAME → VALUE text, each VALUE a number or arithmetic of numbers). Decimals become exact rationals
/// (0.1 = 1/10). Throws synth::Error ("--admittance:1:COL: error: …") for bad text or an unknown name.
GiNaC::ex parse_admittance(const std::string& text, const std::vector<std::pair<std::string, std::string>>& sets,
                           const GiNaC::symbol& s);

}  // namespace isd::synth
