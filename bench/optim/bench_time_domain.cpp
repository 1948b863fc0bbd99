// Timings of the time-domain measures in design problems (issue #31, isd/optim/time_domain.h):
// one evaluation (a simulation of the generated model over a 0.1 m, 0.2 s half-sine bump with the
// default plan: the bump's end plus the settling of the starting design, dt = 1 ms) and one GA
// generation of 60 such evaluations (Scorer::score_all, 1 and 2 threads), and the paper GA's
// initial population plus one generation end to end, on the generated passive and series_isd cars:
// minimise peak(BA) subject to peak(SWS) <= 0.09.
//   bench_time_domain --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include "isd/generated/registry.h"
#include "isd/optim/optimize.h"

#include <benchmark/benchmark.h>

#include "isa_context.h"

#include <memory>
#include <random>
#include <vector>

using namespace isd;
using namespace isd::optim;

namespace {

const char* const kNetworks[] = {"passive", "series_isd"};

DesignProblem bump_problem(const char* network) {
  DesignProblem P;
  P.model = Model(isd_generated_model(network));
  P.base_params = P.model.defaults();
  P.variables = {make_variable(P.model, "k1", 5000, 30000), make_variable(P.model, "c", 200, 3000)};
  if (P.model.param_index("b") >= 0) P.variables.push_back(make_variable(P.model, "b", 0, 300));
  sim::SignalInput b;
  b.name = "bump";
  b.node = "road";
  b.kind = sim::SignalKind::Bump;
  b.amplitude = 0.1, b.duration = 0.2, b.at = 0.1;
  P.road.signals = std::make_shared<sim::InputSet>(sim::InputSet{{b}});
  const int ba = P.model.output_index("BA"), sws = P.model.output_index("SWS");
  P.objectives = {{"peak(BA)", expr_ref({ExprRef::Peak, ba, "BA", {}})}};
  ProblemConstraint k;
  k.lhs = expr_ref({ExprRef::Peak, sws, "SWS", {}});
  k.rhs = expr_number(0.09);
  k.text = "peak(SWS) <= 0.09";
  P.problem_constraints = {k};
  return P;
}

std::vector<std::vector<double>> population(const DesignProblem& P, size_t n) {
  std::mt19937_64 rng(7);
  std::vector<std::vector<double>> xs(n);
  for (auto& x : xs)
    for (const auto& v : P.variables)
      x.push_back(v.lo + (v.hi - v.lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53));
  return xs;
}

void BM_TimeDomainEvaluation(benchmark::State& state) {
  const Scorer s(bump_problem(kNetworks[state.range(0)]));
  const std::vector<double> x = population(s.problem(), 1)[0];
  for (auto _ : state) {
    const Score sc = s.score(x);
    benchmark::DoNotOptimize(sc.J);
  }
  state.SetLabel(kNetworks[state.range(0)]);
  state.counters["steps"] = s.time_domain_plan()->duration_s / s.time_domain_plan()->dt_s;
}
BENCHMARK(BM_TimeDomainEvaluation)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// One generation's evaluations: 60 candidates scored (args: network, threads).
void BM_TimeDomainGeneration(benchmark::State& state) {
  const Scorer s(bump_problem(kNetworks[state.range(0)]));
  const auto xs = population(s.problem(), 60);
  for (auto _ : state) {
    const auto scores = s.score_all(xs, static_cast<unsigned>(state.range(1)));
    benchmark::DoNotOptimize(scores.data());
  }
  state.SetLabel(kNetworks[state.range(0)]);
}
BENCHMARK(BM_TimeDomainGeneration)
    ->Args({0, 1})
    ->Args({0, 2})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The paper GA (population 60) for one generation: the initial population and one generation, 120 evaluations.
void BM_TimeDomainPaperGaOneGeneration(benchmark::State& state) {
  const DesignProblem P = bump_problem(kNetworks[state.range(0)]);
  GaOptions o;
  o.generations = 1;
  o.threads = 2;
  for (auto _ : state) {
    const auto r = optimize_paper_ga(P, o);
    benchmark::DoNotOptimize(r.J);
    state.counters["evaluations"] = static_cast<double>(r.evaluations);
  }
  state.SetLabel(kNetworks[state.range(0)]);
}
BENCHMARK(BM_TimeDomainPaperGaOneGeneration)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
