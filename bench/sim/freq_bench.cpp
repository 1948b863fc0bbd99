// Speed of the frequency responses on the hand-written paper models (isd_reference).
// Target (GitHub issue 4): linear response, 1000 frequencies × all outputs of series_isd ≤ 1 ms.
#include "isd/reference/reference.h"
#include "isd/sim/freq.h"

#include <benchmark/benchmark.h>

namespace {

isd::Model model(const char* name) { return isd::Model(isd_reference_model(name)); }

// freq_response(Linear): prepare, linearise, eigenvalue check, Hessenberg reduction, 1000 solves.
void BM_LinearFreqResponse(benchmark::State& state, const char* name) {
  const isd::Model m = model(name);
  const auto p = m.defaults();
  const auto f = isd::sim::log_space(0.1, 100.0, static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto r = isd::sim::freq_response(m, p, f, isd::sim::FreqMethod::Linear);
    benchmark::DoNotOptimize(r.magnitude.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK_CAPTURE(BM_LinearFreqResponse, passive, "passive")->Arg(1000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_LinearFreqResponse, series_isd, "series_isd")->Arg(1000)->Unit(benchmark::kMicrosecond);

// linear_response: the complex values only (no stability check).
void BM_LinearResponseComplex(benchmark::State& state) {
  const isd::Model m = model("series_isd");
  const auto p = m.defaults();
  const auto f = isd::sim::log_space(0.1, 100.0, static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto h = isd::sim::linear_response(m, p, f);
    benchmark::DoNotOptimize(h.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_LinearResponseComplex)->Arg(1000)->Unit(benchmark::kMicrosecond);

// Nonlinear methods at a strong cubic spring (k3 = 1e7 N/m³, A = 5 cm), 100 frequencies over the
// body resonance: harmonic balance (64 samples/period) and sine dwell (400 steps/period).
void BM_Nonlinear(benchmark::State& state, isd::sim::FreqMethod method) {
  const isd::Model m = model("series_isd");
  auto p = m.defaults();
  p[static_cast<size_t>(m.param_index("eps"))] = 1.0;
  p[static_cast<size_t>(m.param_index("k3"))] = 1e7;
  isd::sim::FreqOptions opt;
  opt.amplitude_m = 0.05;
  const auto f = isd::sim::log_space(0.5, 20.0, static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto r = isd::sim::freq_response(m, p, f, method, opt);
    benchmark::DoNotOptimize(r.magnitude.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK_CAPTURE(BM_Nonlinear, harmonic_balance, isd::sim::FreqMethod::HarmonicBalance)
    ->Arg(100)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Nonlinear, sine_dwell, isd::sim::FreqMethod::SineDwell)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace
