// The derivation's cost against the size of the network (docs/derivation.md, "Cost"): parse and
// derive_linear() (what the load path of `isd rms` / `isd simulate` runs: equations, outputs,
// A, B, C, D, conditions; no symbolic transfer functions) of generated chains of N masses, and of a
// quarter car whose stiffness is a sum of 10⁴ parameters. The chains are written by
// synth::chain_network_text(): each link a spring, a damper and an inerter branch. Complexity is
// fitted over N (`_BigO`, `_RMS`). Report medians: --benchmark_repetitions=5.
#include "isd/synth/chain.h"
#include "isd/synth/derive_linear.h"

#include <benchmark/benchmark.h>

#include <cstdlib>

#include "isa_context.h"

namespace {

using namespace isd;

void derive_text(benchmark::State& state, const std::string& text) {
  size_t states = 0;
  for (auto _ : state) {
    const synth::DerivedModel m = synth::derive_linear(synth::parse_network(text, "bench.isd"));
    states = m.states.size();
    benchmark::DoNotOptimize(m.A.rows());
  }
  state.counters["states"] = static_cast<double>(states);
  state.SetComplexityN(state.range(0));
}

// Series inerter–damper links (the series ISD's branch, a massless node per link): the inertance
// matrix splits into one block per mass.
void BM_DeriveChainSeries(benchmark::State& state) {
  derive_text(state, synth::chain_network_text(static_cast<size_t>(state.range(0)), synth::ChainInerter::Series));
}
BENCHMARK(BM_DeriveChainSeries)
    ->ArgName("masses")
    ->Arg(2)
    ->Arg(4)
    ->Arg(8)
    ->Arg(16)
    ->Arg(32)
    ->Arg(50)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();

// Inerters beside the springs: the inertance matrix couples neighbouring masses. Its symbolic
// inverse grows exponentially with N (4 masses and fewer: the symbolic route); from
// synth::kImplicitInertanceBlock masses on the block takes the M-form route, W = M⁻¹ stand-ins
// (docs/derivation.md, "Two routes for M a = r"), and the cost is polynomial.
void BM_DeriveChainParallel(benchmark::State& state) {
  derive_text(state, synth::chain_network_text(static_cast<size_t>(state.range(0)), synth::ChainInerter::Parallel));
}
BENCHMARK(BM_DeriveChainParallel)
    ->ArgName("masses")
    ->DenseRange(2, 6)
    ->Arg(20)
    ->Arg(50)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();

// The inerter-based shear building (synth::shear_building_network_text): a spring, a damper and an
// inerter between every two floors and between the first floor and the moving base.
void BM_DeriveShearBuilding(benchmark::State& state) {
  derive_text(state, synth::shear_building_network_text(static_cast<size_t>(state.range(0))));
}
BENCHMARK(BM_DeriveShearBuilding)
    ->ArgName("storeys")
    ->Arg(7)
    ->Arg(10)
    ->Arg(14)
    ->Arg(20)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();

void BM_DeriveManyParameters(benchmark::State& state) {
  // Above the default parameter limit (docs/network-format.md, "Limits"): the derivation's cost
  // alone is measured here, not the compile that the limit protects.
  ::setenv("ISD_MAX_PARAMS", "100000", 1);
  derive_text(state, synth::many_parameters_network_text(static_cast<size_t>(state.range(0))));
}
BENCHMARK(BM_DeriveManyParameters)
    ->ArgName("params")
    ->RangeMultiplier(10)
    ->Range(10, 10000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();

}  // namespace

BENCHMARK_MAIN();
