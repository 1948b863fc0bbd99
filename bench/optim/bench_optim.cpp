// Timings of the optimiser: the paper GA (60 × 20) on covariance and on 100 s / 1 ms simulations,
// NSGA-II 200 × 200 on covariance, a Ceres refinement and the paper calibration.
//   bench_optim --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include "isd/optim/calibrate.h"
#include "isd/optim/optimize.h"
#include "isd/reference/reference.h"

#include <benchmark/benchmark.h>

using namespace isd;
using namespace isd::optim;

namespace {

DesignProblem problem(const char* network, sim::RmsMethod method) {
  DesignProblem P;
  P.model = Model(isd_reference_model(network));
  P.base_params = P.model.defaults();
  P.variables = {make_variable(P.model, "k1", 0, 30000), make_variable(P.model, "b", 0, 300),
                 make_variable(P.model, "c", 0, 3000)};
  P.baseline_model = Model(isd_reference_model("passive"));
  P.baseline_params = P.baseline_model.defaults();
  P.method = method;
  P.sim.duration_s = 100.0;
  P.sim.dt_s = 1e-3;
  P.sim.seed = 1;
  return P;
}

void BM_PaperGaCovariance(benchmark::State& state) {
  const DesignProblem P = problem("parallel_isd", sim::RmsMethod::Covariance);
  GaOptions o;
  o.threads = static_cast<unsigned>(state.range(0));
  for (auto _ : state) {
    const auto r = optimize_paper_ga(P, o);
    benchmark::DoNotOptimize(r.J);
    state.counters["evaluations"] = static_cast<double>(r.evaluations);
    state.counters["J"] = r.J;
  }
}
BENCHMARK(BM_PaperGaCovariance)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PaperGaSimulation(benchmark::State& state) {
  const DesignProblem P = problem("parallel_isd", sim::RmsMethod::Simulation);
  GaOptions o;
  o.threads = 2;
  for (auto _ : state) {
    const auto r = optimize_paper_ga(P, o);
    benchmark::DoNotOptimize(r.J);
    state.counters["evaluations"] = static_cast<double>(r.evaluations);
    state.counters["J"] = r.J;
  }
}
BENCHMARK(BM_PaperGaSimulation)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

void BM_Nsga2Covariance(benchmark::State& state) {
  const DesignProblem P = problem("series_isd", sim::RmsMethod::Covariance);
  Nsga2Options o;
  o.population = 200;
  o.generations = 200;
  o.threads = 2;
  for (auto _ : state) {
    const auto r = optimize_nsga2(P, o);
    benchmark::DoNotOptimize(r.J);
    state.counters["evaluations"] = static_cast<double>(r.evaluations);
    state.counters["front"] = static_cast<double>(r.pareto.size());
  }
}
BENCHMARK(BM_Nsga2Covariance)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RefineCovariance(benchmark::State& state) {
  const DesignProblem P = problem("parallel_isd", sim::RmsMethod::Covariance);
  GaOptions o;
  const OptimizeResult ga = optimize_paper_ga(P, o);
  for (auto _ : state) {
    OptimizeResult r = ga;
    const auto rep = refine(P, r);
    benchmark::DoNotOptimize(rep.final_J);
    state.counters["iterations"] = rep.iterations;
  }
}
BENCHMARK(BM_RefineCovariance)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CalibratePaper(benchmark::State& state) {
  const auto cases = paper_calibration_cases(Model(isd_reference_model("passive")),
                                             Model(isd_reference_model("parallel_isd")),
                                             Model(isd_reference_model("series_isd")));
  for (auto _ : state) {
    const auto r = calibrate(cases, sim::RoadSpec{});
    benchmark::DoNotOptimize(r.cost);
    state.counters["max_rel_residual"] = r.max_relative_residual;
  }
}
BENCHMARK(BM_CalibratePaper)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
