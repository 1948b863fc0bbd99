// Speed of the analyses on the reference models (and on the generated ones when available).
// Targets (docs/analysis.md): covariance RMS of the 6-state augmented series model ≤ 5 µs;
// single-trajectory RK4 ≥ 30 M steps/s; 100 s at 1 ms ≤ 3 ms including noise generation (issue
// #21); normal variates ≥ 500 M/s (normal_source_fill, against the polar method it replaced).
// CVODE against RK4 per simulated second, on series_isd and on the stiff Maxwell-mount quarter car.
//   bench_sim --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include "isd/codegen/loader.h"
#include "isd/reference/reference.h"
#include "isd/sim/analysis.h"
#ifdef ISD_BENCH_HAVE_GENERATED
#include "isd/generated/registry.h"
#endif

#include <benchmark/benchmark.h>

#include "isa_context.h"

#include <cmath>
#include <memory>
#include <random>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

using namespace isd::sim;

namespace {

/// The same table without the fused kernels: what the simulator runs for a model without them.
const isd_model* without_kernels(const isd_model* m) {
  if (m == nullptr) return nullptr;
  static std::vector<std::unique_ptr<isd_model>> keep;
  keep.push_back(std::make_unique<isd_model>(*m));
  keep.back()->simulate_road = nullptr;
  keep.back()->simulate_road_batch = nullptr;
  return keep.back().get();
}

const isd_model* find_model(const std::string& which) {
  // "ref:NAME" or "gen:NAME"; "generic-ref:NAME" / "generic-gen:NAME" without the fused kernels
  if (which.rfind("generic-", 0) == 0) return without_kernels(find_model(which.substr(8)));
  const std::string name = which.substr(4);
  if (which.rfind("ref:", 0) == 0) return isd_reference_model(name.c_str());
#ifdef ISD_BENCH_HAVE_GENERATED
  return isd_generated_model(name.c_str());
#else
  return nullptr;
#endif
}

void covariance(benchmark::State& state, const std::string& which) {
  const isd_model* t = find_model(which);
  if (t == nullptr) return state.SkipWithError("model not available");
  const isd::Model m(t);
  auto p = m.defaults();
  const RoadSpec road;
  const int ic = m.param_index("c");
  double sink = 0;
  for (auto _ : state) {
    p[static_cast<size_t>(ic)] += 1e-9;  // a fresh design each time, as an optimiser would
    const RmsResult r = rms_covariance(m, p, road);
    sink += r.rms[0];
  }
  benchmark::DoNotOptimize(sink);
}

void equivalent(benchmark::State& state, const std::string& which) {
  const isd_model* t = find_model(which);
  if (t == nullptr) return state.SkipWithError("model not available");
  const isd::Model m(t);
  auto p = m.defaults();
  p[static_cast<size_t>(m.param_index("eps"))] = 1;
  p[static_cast<size_t>(m.param_index("k3"))] = 2e7;
  const RoadSpec road;
  for (auto _ : state) benchmark::DoNotOptimize(rms_equivalent_linearization(m, p, road));
}

// 100 s after a 5 s transient at dt = 1 ms: 105 000 RK4 steps, noise generation included.
void simulation(benchmark::State& state, const std::string& which) {
  const isd_model* t = find_model(which);
  if (t == nullptr) return state.SkipWithError("model not available");
  const isd::Model m(t);
  const auto p = m.defaults();
  SimOptions o;
  o.duration_s = 100;
  o.dt_s = 1e-3;
  for (auto _ : state) benchmark::DoNotOptimize(rms_simulation(m, p, RoadSpec{}, o));
  const double steps = (o.duration_s + o.transient_s) / o.dt_s;
  state.counters["steps_per_s"] =
      benchmark::Counter(steps * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// 64 parameter sets on one road, advanced together (simulate_road_batch, or rhs_batch without it).
void batch(benchmark::State& state, const std::string& which) {
  const isd_model* t = find_model(which);
  if (t == nullptr) return state.SkipWithError("model not available");
  const isd::Model m(t);
  std::vector<std::vector<double>> ps;
  for (int i = 0; i < 64; ++i) {
    auto p = m.defaults();
    p[static_cast<size_t>(m.param_index("c"))] *= 0.7 + 0.01 * i;
    ps.push_back(p);
  }
  SimOptions o;
  o.duration_s = 100;
  for (auto _ : state) benchmark::DoNotOptimize(rms_simulation_batch(m, ps, RoadSpec{}, o));
  const double steps = 64 * (o.duration_s + o.transient_s) / o.dt_s;
  state.counters["member_steps_per_s"] =
      benchmark::Counter(steps * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// The generator NormalSource replaced (issue #21): Marsaglia's polar method on std::mt19937_64, kept
// here only so that one run shows both speeds.
void polar_mt19937_fill(benchmark::State& state) {
  std::mt19937_64 engine(1);
  bool has_spare = false;
  double spare = 0;
  auto next = [&] {
    if (has_spare) {
      has_spare = false;
      return spare;
    }
    constexpr double k2to53 = 1.0 / 9007199254740992.0;
    double u, v, s;
    do {
      u = 2.0 * static_cast<double>(engine() >> 11) * k2to53 - 1.0;
      v = 2.0 * static_cast<double>(engine() >> 11) * k2to53 - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double f = std::sqrt(-2.0 * std::log(s) / s);
    spare = v * f;
    has_spare = true;
    return u * f;
  };
  std::vector<double> buf(4096);
  for (auto _ : state) {
    for (double& x : buf) x = next();
    benchmark::DoNotOptimize(buf.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * 4096);
}

/// The stiff quarter car (tests/networks/qc_maxwell_mount.isd, a Maxwell top mount with time
/// constant 0.1 ms), compiled on first use into a private cache that is removed at exit.
const isd::Model& maxwell() {
  static const std::filesystem::path dir = [] {
    std::string t = (std::filesystem::temp_directory_path() / "isd-bench-XXXXXX").string();
    if (::mkdtemp(t.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    std::atexit([] { std::filesystem::remove_all(dir); });
    return std::filesystem::path(t);
  }();
  static const isd::codegen::LoadedNetwork net = [] {
    isd::codegen::LoadOptions o;
    o.cache_dir = dir.string();
    return isd::codegen::load_network(ISD_TEST_NETWORKS_DIR "/qc_maxwell_mount.isd", o);
  }();
  return net.model;
}

// Cost per simulated second of each integrator (issue #21): 10 s (1 s transient + 9 s recorded)
// per iteration, road noise and batch means included; the counter is CPU seconds per simulated
// second. RK4 runs where it is stable (on the stiff network only at a step below its 0.28 ms limit).
void integrator(benchmark::State& state, const std::string& which, Integrator integ, double dt) {
  const isd::Model m = which == "qc_maxwell_mount" ? maxwell() : isd::Model(find_model("ref:" + which));
  const auto p = m.defaults();
  SimOptions o;
  o.integrator = integ;
  o.dt_s = dt;
  o.transient_s = 1;
  o.duration_s = 9;
  for (auto _ : state) {
    const RmsResult r = rms_simulation(m, p, RoadSpec{}, o);
    if (!r.ok()) return state.SkipWithError(r.message.c_str());
    benchmark::DoNotOptimize(r.rms.data());
  }
  state.counters["cpu_s_per_sim_s"] = benchmark::Counter(10.0 * static_cast<double>(state.iterations()),
                                                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void road_noise(benchmark::State& state) {
  NormalSource src(1);
  std::vector<double> buf(4096);
  for (auto _ : state) {
    src.fill(buf.data(), buf.size(), 1.0);
    benchmark::DoNotOptimize(buf.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * 4096);
}

}  // namespace

int main(int argc, char** argv) {
  for (const char* src : {"ref", "gen"})
    for (const char* name : {"passive", "parallel_isd", "series_isd"}) {
      const std::string which = std::string(src) + ":" + name;
      if (find_model(which) == nullptr) continue;
      benchmark::RegisterBenchmark(("covariance/" + which).c_str(), covariance, which)->Unit(benchmark::kMicrosecond);
      benchmark::RegisterBenchmark(("equivalent_linearization/" + which).c_str(), equivalent, which)
          ->Unit(benchmark::kMicrosecond);
      benchmark::RegisterBenchmark(("simulation_100s_1ms/" + which).c_str(), simulation, which)
          ->Unit(benchmark::kMillisecond);
      benchmark::RegisterBenchmark(("batch64_100s_1ms/" + which).c_str(), batch, which)->Unit(benchmark::kMillisecond);
    }
  // The generic loops (kernels removed from the table), for the fused-vs-generic ratio.
  for (const char* which : {"generic-ref:series_isd", "generic-gen:series_isd"}) {
    if (find_model(which) == nullptr) continue;
    benchmark::RegisterBenchmark((std::string("simulation_100s_1ms/") + which).c_str(), simulation, which)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((std::string("batch64_100s_1ms/") + which).c_str(), batch, which)
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::RegisterBenchmark("normal_source_fill", road_noise)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("normal_polar_mt19937_fill (replaced)", polar_mt19937_fill)
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("integrator_10s/rk4/series_isd/dt=1ms", integrator, "series_isd", Integrator::Rk4, 1e-3)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("integrator_10s/cvode/series_isd/dt=1ms", integrator, "series_isd", Integrator::Cvode,
                               1e-3)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("integrator_10s/rk4/qc_maxwell_mount/dt=0.25ms", integrator, "qc_maxwell_mount",
                               Integrator::Rk4, 2.5e-4)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("integrator_10s/cvode/qc_maxwell_mount/dt=1ms", integrator, "qc_maxwell_mount",
                               Integrator::Cvode, 1e-3)
      ->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
