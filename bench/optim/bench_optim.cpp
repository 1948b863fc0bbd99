// Timings of the optimiser: the paper GA (60 × 20) on covariance and on 100 s / 1 ms simulations,
// NSGA-II 200 × 200 on covariance, a Ceres refinement and the paper calibration; the refinement with
// exact (Lyapunov-sensitivity) against numeric derivatives from the same start, and the covariance
// gradient against the 2·n_params + 1 rms_covariance calls of central differences.
//   bench_optim --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include "isd/optim/calibrate.h"
#include "isd/optim/optimize.h"
#include "isd/generated/registry.h"
#include "isd/reference/reference.h"

#include <benchmark/benchmark.h>

#include "isa_context.h"

#include <algorithm>
#include <cmath>
#include <vector>

using namespace isd;
using namespace isd::optim;

namespace {

// The generated models are what `isd optimize` runs (baseline: the shipped, calibrated passive
// suspension); `reference` selects the hand-written ones (their own passive defaults).
DesignProblem problem(const char* network, sim::RmsMethod method, bool reference = false) {
  auto table = [&](const char* name) { return reference ? isd_reference_model(name) : isd_generated_model(name); };
  DesignProblem P;
  P.model = Model(table(network));
  P.base_params = P.model.defaults();
  P.variables = {make_variable(P.model, "k1", 0, 30000), make_variable(P.model, "b", 0, 300),
                 make_variable(P.model, "c", 0, 3000)};
  P.baseline_model = Model(table("passive"));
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
  const DesignProblem P = problem("parallel_isd", sim::RmsMethod::Covariance, /*reference=*/true);
  GaOptions o;
  const OptimizeResult ga = optimize_paper_ga(P, o);
  for (auto _ : state) {
    OptimizeResult r = ga;
    const auto rep = refine(P, r);
    benchmark::DoNotOptimize(rep.final_J);
    state.counters["iterations"] = rep.iterations;
    state.counters["J"] = rep.final_J;
    state.counters["rms_evaluations"] = static_cast<double>(rep.rms_evaluations);
  }
  state.SetLabel("reference models: numeric (no linear_p)");
}
BENCHMARK(BM_RefineCovariance)->Unit(benchmark::kMillisecond)->UseRealTime();

// The linear series problem on the generated models (they provide linear_p), calibrated passive
// baseline and road (docs/calibration.md); both refinements start from the same GA optimum.
DesignProblem series_generated() {
  DesignProblem P;
  P.model = Model(isd_generated_model("series_isd"));
  P.base_params = P.model.defaults();
  P.base_params[static_cast<size_t>(P.model.param_index("eps"))] = 0.0;
  P.base_params[static_cast<size_t>(P.model.param_index("k3"))] = 0.0;
  P.variables = {make_variable(P.model, "k1", 0, 30000), make_variable(P.model, "b", 0, 300),
                 make_variable(P.model, "c", 0, 3000)};
  P.baseline_model = Model(isd_generated_model("passive"));
  P.baseline_params = P.baseline_model.defaults();
  P.road.intensity_scale = 0.507;
  P.road.f0_hz = 1.26;
  return P;
}

void BM_RefineSeries(benchmark::State& state) {
  const bool exact = state.range(0) != 0;
  const DesignProblem P = series_generated();
  GaOptions go;
  go.threads = 1;
  const OptimizeResult ga = optimize_paper_ga(P, go);
  RefineOptions o;
  o.exact_derivatives = exact;
  for (auto _ : state) {
    OptimizeResult r = ga;
    const auto rep = refine(P, r, o);
    benchmark::DoNotOptimize(rep.final_J);
    if (rep.exact != exact) state.SkipWithError("refine did not use the requested derivatives");
    state.counters["J"] = rep.final_J;
    state.counters["iterations"] = rep.iterations;
    state.counters["rms_evaluations"] = static_cast<double>(rep.rms_evaluations);
    state.counters["jacobians"] = static_cast<double>(rep.jacobian_evaluations);
  }
  state.SetLabel(exact ? "exact (Lyapunov sensitivity)" : "numeric (central differences)");
}
BENCHMARK(BM_RefineSeries)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

// All n_params derivatives of the RMS at the series defaults: one gradient call (Arg 1) against
// central differences, 2·n_params + 1 rms_covariance calls (Arg 0).
void BM_CovarianceGradient(benchmark::State& state) {
  const bool exact = state.range(0) != 0;
  const Model m(isd_generated_model("series_isd"));
  const std::vector<double> p = m.defaults();
  const sim::RoadSpec road;
  for (auto _ : state) {
    if (exact) {
      const auto g = sim::rms_covariance_gradient(m, p, road);
      benchmark::DoNotOptimize(g.d_rms.data());
    } else {
      benchmark::DoNotOptimize(sim::rms_covariance(m, p, road).rms.data());
      for (size_t k = 0; k < p.size(); ++k) {
        std::vector<double> q = p;
        const double h = 1e-5 * std::max(std::fabs(p[k]), 1e-3);
        q[k] = p[k] + h;
        benchmark::DoNotOptimize(sim::rms_covariance(m, q, road).rms.data());
        q[k] = p[k] - h;
        benchmark::DoNotOptimize(sim::rms_covariance(m, q, road).rms.data());
      }
    }
  }
  state.counters["n_params"] = static_cast<double>(p.size());
  state.SetLabel(exact ? "rms_covariance_gradient" : "2 n_params + 1 rms_covariance");
}
BENCHMARK(BM_CovarianceGradient)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

void BM_CalibratePaper(benchmark::State& state) {
  const auto cases =
      paper_calibration_cases(Model(isd_reference_model("passive")), Model(isd_reference_model("parallel_isd")),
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
