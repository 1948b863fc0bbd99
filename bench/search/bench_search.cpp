// The structure search's cost (docs/search.md, "Speed"): the whole `isd enumerate` of qc_slot's strut
// for J1 = rms(BA) under a white road velocity, up to N elements of any kind, with the default GA
// (60 × 20) and the exact-gradient refinement, on one thread and on two. Counters: the distinct
// candidates and the time per candidate (derivation, numeric model, GA and refinement; the
// de-duplication is in the total only). Report medians: --benchmark_repetitions=5.
#include "isd/search/enumerate.h"
#include "isd/synth/network.h"

#include <benchmark/benchmark.h>

#include "isa_context.h"

namespace {

using namespace isd;

void BM_Enumerate(benchmark::State& state) {
  const synth::Network host = synth::parse_network_file(std::string(ISD_SOURCE_DIR) + "/networks/qc_slot.isd");
  search::EnumerateOptions o;
  o.budget.max_elements = static_cast<int>(state.range(0));
  o.road.f0_hz = 0.0;
  o.ga.threads = static_cast<unsigned>(state.range(1));
  o.problem = [](const Model& model, optim::DesignProblem& pb) {
    pb.objectives = {{"J1", optim::expr_ref({optim::ExprRef::Rms, model.output_index("BA"), "BA", {}})}};
    pb.outputs = model.output_names();
  };
  size_t count = 0;
  double per_candidate = 0;
  for (auto _ : state) {
    const search::EnumerateResult r = search::enumerate_slot(host, "strut", o);
    count = r.count;
    double s = 0;
    for (const auto& c : r.candidates) s += c.derive_seconds + c.optimise_seconds;
    per_candidate = s / static_cast<double>(r.count);
    benchmark::DoNotOptimize(r.candidates.data());
  }
  state.counters["candidates"] = static_cast<double>(count);
  state.counters["ms_per_candidate"] = 1e3 * per_candidate;
}
BENCHMARK(BM_Enumerate)
    ->ArgsProduct({{1, 2, 3}, {1, 2}})
    ->ArgNames({"N", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Enumerate)
    ->Args({4, 2})
    ->ArgNames({"N", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
