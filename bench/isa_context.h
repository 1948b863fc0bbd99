// Names the instruction sets of a benchmark run in its report: Google Benchmark prints custom
// context in the header of the console output and in the JSON's "context", so every figure says
// what it was measured on. Include it once in each benchmark program.
#pragma once

#include "isd/model.h"

#include <benchmark/benchmark.h>

#include <string>

namespace isd::bench {

/// The widest vector extension this CPU has, as isd_model::target names them.
inline std::string cpu_isa() {
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f")) return "avx512";
  if (__builtin_cpu_supports("avx2")) return "avx2";
  if (__builtin_cpu_supports("avx")) return "avx";
  return "sse2";
}

/// Adds a line to every report's context (before main: benchmarks register there too).
inline bool add_context(const std::string& key, const std::string& value) {
  benchmark::AddCustomContext(key, value);
  return true;
}

inline const bool kIsaContext =
    add_context("cpu_isa", cpu_isa()) && add_context("bench_compiled_for", ISD_COMPILED_TARGET);

}  // namespace isd::bench
