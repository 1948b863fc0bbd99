// Speed of the emitted code: generated/ (or, while bootstrapping, the same code compiled at run time)
// against the hand-written reference and GiNaC interpretation of the DerivedModel, series ISD;
// and the fused road kernels (simulate_road, simulate_road_batch) of generated/ and reference/.
#include "isd/codegen/loader.h"
#include "isd/generated/registry.h"
#include "isd/reference/reference.h"
#include "isa_context.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

// generated/series_isd.cpp compiled for the x86-64 baseline (bench/codegen/CMakeLists.txt).
extern "C" const isd_model* isd_model_series_isd_x86_64(void);

namespace {

constexpr int kSteps = 100000;
constexpr double kDt = 1e-3;
constexpr size_t kSets = 64;

// The nonlinear spring switched on, so the cubic terms are exercised too.
std::vector<double> params(const isd_model& m) {
  std::vector<double> p(m.param_default, m.param_default + m.n_params);
  for (int i = 0; i < m.n_params; ++i) {
    if (std::string(m.param_names[i]) == "eps") p[static_cast<size_t>(i)] = 0.5;
    if (std::string(m.param_names[i]) == "k3") p[static_cast<size_t>(i)] = 200;
  }
  return p;
}

const std::vector<double>& road() {
  static const std::vector<double> q = [] {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> U(-0.01, 0.01);
    std::vector<double> v(kSteps);
    double s = 0;
    for (auto& x : v) x = s = 0.99 * s + U(rng);  // a smooth-ish seeded profile
    return v;
  }();
  return q;
}

const isd_model& generated() {
  static const isd::Model m = [] {
    if (const isd_model* g = isd_generated_model("series_isd")) return isd::Model(g);
    return isd::codegen::load_network("series_isd").model;  // same emitted code, compiled -O3 -march=native
  }();
  return m.raw();
}
const isd_model& reference() { return *isd_reference_model("series_isd"); }
const isd_model& generated_x86_64() { return *isd_model_series_isd_x86_64(); }

// What the two generated tables were compiled for, and their batch kernels' block widths.
std::string target_of(const isd_model& m) {
  return std::string(m.target != nullptr ? m.target : "?") + ", batch blocks of " + std::to_string(m.batch_lanes);
}

// RK4 with the road held over each step: the same loop for every model.
template <class Rhs>
double rk4(Rhs&& f, size_t n, int steps) {
  std::array<double, 16> x{}, k1{}, k2{}, k3{}, k4{}, t{};
  const auto& q = road();
  for (int s = 0; s < steps; ++s) {
    const double u[3] = {q[static_cast<size_t>(s) % q.size()], 0, 0};
    f(x.data(), u, k1.data());
    for (size_t j = 0; j < n; ++j) t[j] = x[j] + 0.5 * kDt * k1[j];
    f(t.data(), u, k2.data());
    for (size_t j = 0; j < n; ++j) t[j] = x[j] + 0.5 * kDt * k2[j];
    f(t.data(), u, k3.data());
    for (size_t j = 0; j < n; ++j) t[j] = x[j] + kDt * k3[j];
    f(t.data(), u, k4.data());
    for (size_t j = 0; j < n; ++j) x[j] += kDt / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
  }
  return x[0];
}

void compiled_rhs(benchmark::State& state, const isd_model& m) {
  const isd::Prepared p = isd::prepare(isd::Model(&m), params(m));
  std::vector<double> x(static_cast<size_t>(m.n_states), 0.01), f(x.size());
  const double u[3] = {0.005, 0, 0};
  for (auto _ : state) {
    m.rhs(p.cache.data(), x.data(), u, f.data());
    benchmark::DoNotOptimize(f.data());
    benchmark::ClobberMemory();
  }
}

void compiled_rk4(benchmark::State& state, const isd_model& m) {
  const isd::Prepared p = isd::prepare(isd::Model(&m), params(m));
  const double* cache = p.cache.data();
  for (auto _ : state)
    benchmark::DoNotOptimize(rk4([&](const double* x, const double* u, double* d) { m.rhs(cache, x, u, d); },
                                 static_cast<size_t>(m.n_states), kSteps));
  state.counters["steps_per_s"] =
      benchmark::Counter(double(kSteps) * double(state.iterations()), benchmark::Counter::kIsRate);
}

// The caches of kSets parameter sets (each parameter ×U(0.9, 1.1), seeded), structure of arrays.
std::vector<double> batch_cache(const isd_model& m) {
  const size_t nc = static_cast<size_t>(m.n_cache);
  std::vector<double> cache(std::max<size_t>(nc, 1) * kSets);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(0.9, 1.1);
  for (size_t i = 0; i < kSets; ++i) {
    std::vector<double> p = params(m);
    for (double& v : p) v *= U(rng);
    const isd::Prepared pr = isd::prepare(isd::Model(&m), p);
    for (size_t k = 0; k < nc; ++k) cache[k * kSets + i] = pr.cache[k];
  }
  return cache;
}

void compiled_rk4_batch(benchmark::State& state, const isd_model& m) {
  const size_t n = static_cast<size_t>(m.n_states);
  const std::vector<double> cache = batch_cache(m);
  const int steps = kSteps / 10;
  std::vector<double> x(n * kSets), t(x.size()), k1(x.size()), k2(x.size()), k3(x.size()), k4(x.size()),
      u(3 * kSets, 0.0);
  const auto& q = road();
  for (auto _ : state) {
    std::fill(x.begin(), x.end(), 0.0);
    for (int s = 0; s < steps; ++s) {
      std::fill(u.begin(), u.begin() + kSets, q[static_cast<size_t>(s)]);
      m.rhs_batch(kSets, cache.data(), x.data(), u.data(), k1.data());
      for (size_t j = 0; j < x.size(); ++j) t[j] = x[j] + 0.5 * kDt * k1[j];
      m.rhs_batch(kSets, cache.data(), t.data(), u.data(), k2.data());
      for (size_t j = 0; j < x.size(); ++j) t[j] = x[j] + 0.5 * kDt * k2[j];
      m.rhs_batch(kSets, cache.data(), t.data(), u.data(), k3.data());
      for (size_t j = 0; j < x.size(); ++j) t[j] = x[j] + kDt * k3[j];
      m.rhs_batch(kSets, cache.data(), t.data(), u.data(), k4.data());
      for (size_t j = 0; j < x.size(); ++j) x[j] += kDt / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
    }
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["set_steps_per_s"] =
      benchmark::Counter(double(steps) * double(kSets) * double(state.iterations()), benchmark::Counter::kIsRate);
}

// The fused kernels: the whole road-driven RK4 loop in one call (isd_model::simulate_road), the
// rhs inlined. Same step counts as the loops above; the noise is a seeded held-noise sequence.
const std::vector<double>& noise() {
  static const std::vector<double> w = [] {
    std::mt19937_64 rng(11);
    std::normal_distribution<double> N(0.0, 1.0 / std::sqrt(kDt));  // only a benchmark input
    std::vector<double> v(kSteps);
    for (auto& x : v) x = N(rng);
    return v;
  }();
  return w;
}
constexpr double kPole = 0.6283, kGain = 0.05;  // a and g of a road filter (any stable values)

void fused_rk4(benchmark::State& state, const isd_model& m) {
  if (m.simulate_road == nullptr) return state.SkipWithError("no fused kernel");
  const isd::Prepared p = isd::prepare(isd::Model(&m), params(m));
  std::vector<double> z(static_cast<size_t>(m.n_states) + 1), sy(static_cast<size_t>(m.n_outputs)), sy2(sy.size());
  for (auto _ : state) {
    std::fill(z.begin(), z.end(), 0.0);
    const size_t done = m.simulate_road(p.cache.data(), z.data(), noise().data(), kSteps, kDt, kPole, kGain, 1e6,
                                        sy.data(), sy2.data());
    benchmark::DoNotOptimize(done);
    benchmark::DoNotOptimize(z.data());
  }
  state.counters["steps_per_s"] =
      benchmark::Counter(double(kSteps) * double(state.iterations()), benchmark::Counter::kIsRate);
}

void fused_rk4_batch(benchmark::State& state, const isd_model& m) {
  if (m.simulate_road_batch == nullptr) return state.SkipWithError("no fused kernel");
  const size_t n = static_cast<size_t>(m.n_states), ny = static_cast<size_t>(m.n_outputs);
  const std::vector<double> cache = batch_cache(m);
  const int steps = kSteps / 10;
  std::vector<double> x(n * kSets), sy(ny * kSets), sy2(sy.size());
  std::vector<unsigned char> alive(kSets, 1);
  std::vector<size_t> fail(kSets);
  for (auto _ : state) {
    std::fill(x.begin(), x.end(), 0.0);
    double q = 0;
    const size_t done = m.simulate_road_batch(kSets, cache.data(), x.data(), &q, noise().data(), steps, kDt, kPole,
                                              kGain, 1e6, alive.data(), fail.data(), sy.data(), sy2.data());
    benchmark::DoNotOptimize(done);
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["set_steps_per_s"] =
      benchmark::Counter(double(steps) * double(kSets) * double(state.iterations()), benchmark::Counter::kIsRate);
}

// GiNaC interpretation: substitute parameters once, then states and input per call, evalf.
struct Interpreted {
  isd::synth::DerivedModel dm;
  std::vector<GiNaC::ex> rhs;
  Interpreted() : dm(isd::codegen::load_network("series_isd").derived) {
    const std::vector<double> p = params(generated());
    GiNaC::exmap pm;
    for (size_t i = 0; i < dm.params.size(); ++i) pm[dm.params[i]] = p[i];
    for (const auto& e : dm.rhs) rhs.push_back(e.subs(pm));
  }
  void operator()(const double* x, const double* u, double* d) const {
    GiNaC::exmap m;
    for (size_t j = 0; j < dm.states.size(); ++j) m[dm.states[j]] = x[j];
    for (size_t k = 0; k < 3; ++k) m[dm.inputs[k]] = u[k];
    for (size_t j = 0; j < rhs.size(); ++j) d[j] = GiNaC::ex_to<GiNaC::numeric>(rhs[j].subs(m).evalf()).to_double();
  }
};
const Interpreted& interpreted() {
  static const Interpreted i;
  return i;
}

void BM_Rhs_Generated(benchmark::State& s) { compiled_rhs(s, generated()); }
void BM_Rhs_Reference(benchmark::State& s) { compiled_rhs(s, reference()); }
void BM_Rhs_Interpreted(benchmark::State& s) {
  const Interpreted& f = interpreted();
  std::vector<double> x(f.dm.states.size(), 0.01), d(x.size());
  const double u[3] = {0.005, 0, 0};
  for (auto _ : s) {
    f(x.data(), u, d.data());
    benchmark::DoNotOptimize(d.data());
  }
}
void BM_RK4_Generated(benchmark::State& s) { compiled_rk4(s, generated()); }
void BM_RK4_Reference(benchmark::State& s) { compiled_rk4(s, reference()); }
void BM_RK4_Interpreted(benchmark::State& s) {
  const Interpreted& f = interpreted();
  constexpr int steps = 200;  // per-step time is what is compared
  for (auto _ : s) benchmark::DoNotOptimize(rk4(f, f.dm.states.size(), steps));
  s.counters["steps_per_s"] = benchmark::Counter(double(steps) * double(s.iterations()), benchmark::Counter::kIsRate);
}
void BM_RK4Batch64_Generated(benchmark::State& s) { compiled_rk4_batch(s, generated()); }
void BM_RK4Batch64_Reference(benchmark::State& s) { compiled_rk4_batch(s, reference()); }
void BM_FusedRK4_Generated(benchmark::State& s) { fused_rk4(s, generated()); }
void BM_FusedRK4_Reference(benchmark::State& s) { fused_rk4(s, reference()); }
void BM_FusedBatch64_Generated(benchmark::State& s) { fused_rk4_batch(s, generated()); }
void BM_FusedBatch64_Reference(benchmark::State& s) { fused_rk4_batch(s, reference()); }
void BM_Rhs_Generated_x86_64(benchmark::State& s) { compiled_rhs(s, generated_x86_64()); }
void BM_FusedRK4_Generated_x86_64(benchmark::State& s) { fused_rk4(s, generated_x86_64()); }
void BM_FusedBatch64_Generated_x86_64(benchmark::State& s) { fused_rk4_batch(s, generated_x86_64()); }

BENCHMARK(BM_Rhs_Generated);
BENCHMARK(BM_Rhs_Reference);
BENCHMARK(BM_Rhs_Interpreted);
BENCHMARK(BM_RK4_Generated)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RK4_Reference)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RK4_Interpreted)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RK4Batch64_Generated)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RK4Batch64_Reference)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FusedRK4_Generated)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FusedRK4_Reference)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FusedBatch64_Generated)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FusedBatch64_Reference)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Rhs_Generated_x86_64);
BENCHMARK(BM_FusedRK4_Generated_x86_64)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FusedBatch64_Generated_x86_64)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  isd::bench::add_context("generated_series_isd", target_of(generated()));
  isd::bench::add_context("generated_series_isd_x86_64", target_of(generated_x86_64()));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
