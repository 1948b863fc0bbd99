// synth/src/network_limits.h — the size limits of a network and its composition, checked before
// the work (internal; docs/network-format.md, "Limits").
#pragma once

#include <cstddef>
#include <map>
#include <string>

namespace isd::synth::detail {

/// Every limit, from its default or its environment variable (ISD_MAX_USE_DEPTH, ISD_MAX_STATEMENTS,
/// ISD_MAX_ELEMENTS, ISD_MAX_PARTS, ISD_MAX_PARAMS, ISD_MAX_STATES). Throws Error naming the
/// variable when one is set to anything but a positive whole number.
struct Limits {
  std::size_t use_depth = 64;      ///< files in a chain of `use`, the main file included
  std::size_t statements = 50000;  ///< statements in all files read (each file once)
  std::size_t elements = 5000;     ///< elements, levers and bodies once every `use` is flattened
  std::size_t parts = 5000;        ///< `use` statements once flattened (a part counts each time used)
  std::size_t params = 1000;       ///< parameters once flattened (each one is code to compile)
  std::size_t states = 200;        ///< states of the derived model, checked before any symbolic solve
};
Limits limits();

/// Reads `text` (the file `file`) and, without parsing any expression, every file its `use`
/// statements reach (each file once, iteratively); refuses with FILE:LINE:COL, before any other
/// work, a chain of `use` deeper than the limit, more statements than the limit, or a composition
/// that would flatten to more elements, parts or parameters than the limits (the count it would
/// reach is in the message). Returns the texts read, by canonical path, for the reader to use, so
/// that what was counted is what is read. A file that cannot be found or read, and a cycle of `use`,
/// are left to the reader, which reports them.
std::map<std::string, std::string> plan_composition(const std::string& text, const std::string& file,
                                                    const Limits& limits);

}  // namespace isd::synth::detail
