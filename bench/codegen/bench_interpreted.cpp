// The linearisation interpreted (isd/codegen/interpreted.h, no compiler) against the compiled
// table of the same network: prepare() + linear() (what every covariance, freq, modes and hinf
// evaluation starts with), linear_p() (the exact gradient's derivatives), and a whole covariance
// RMS on each. Networks: series_isd (5 states, its built-in table) and a 9-state half car with a
// series inerter strut at the front (compiled at start into the model cache). Not a test; the
// figures are in docs/codegen.md.
#include "isd/codegen/interpreted.h"
#include "isd/codegen/loader.h"
#include "isd/generated/registry.h"
#include "isd/sim/analysis.h"
#include "isd/synth/derive_linear.h"
#include "isa_context.h"

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

// networks/half_car.isd with the shipped series strut (k ∥ (b in series with c)) at the front.
const char* kNineStateCar = R"(network nine_car
param ms  = 700
param Iy  = 1050
param a   = 1.2
param l   = 2.7
param muf = 40
param mur = 35
param kt  = 200000
body  car m = ms Iy = Iy
point front_top car x = a
point rear_top  car x = a - l
mass front_wheel front_hub muf
mass rear_wheel  rear_hub  mur
use front series_strut   front_top front_hub k = 25000 c = 1800 b = 200
use rear  parallel_strut rear_top  rear_hub  k = 22000 c = 1600 b = 0
spring front_tyre front_hub front_road k = kt
spring rear_tyre  rear_hub  rear_road  k = kt
road front_road
road rear_road delay = l/speed
output BA    = heave_acc(car)
output PA    = pitch_acc(car)
output SWS_f = disp(front_top) - disp(front_hub)
output SWS_r = disp(rear_top) - disp(rear_hub)
output DTL_f = force(front_tyre)
output DTL_r = force(rear_tyre)
)";

struct Pair {
  isd::Model compiled, interpreted;
};

// Both tables of a network, made once.
const Pair& models(const std::string& which) {
  static std::map<std::string, Pair> made;
  auto it = made.find(which);
  if (it != made.end()) return it->second;
  std::string path = which;
  if (which == "nine_car") {
    path = (std::filesystem::temp_directory_path() / ("isd-bench-nine_car-" + std::to_string(::getpid()) + ".isd"))
               .string();
    std::ofstream(path) << kNineStateCar;
  }
  isd::codegen::LoadOptions lo;
  lo.want_derived = false;  // (with it, the symbolic transfer functions: minutes for 9 states)
  const isd::codegen::LoadedNetwork ln = isd::codegen::load_network(path, lo);
  const isd::synth::DerivedModel dm =
      isd::synth::derive_linear(isd::synth::parse_network_file(isd::codegen::resolve_network(path)));
  if (which == "nine_car") std::filesystem::remove(path);
  Pair p{ln.model, isd::codegen::interpreted_model(dm)};
  return made.emplace(which, std::move(p)).first->second;
}

const isd::Model& pick(const std::string& network, bool interpreted) {
  const Pair& p = models(network);
  return interpreted ? p.interpreted : p.compiled;
}

void prepare_linear(benchmark::State& state, const std::string& network, bool interpreted) {
  const isd::Model& m = pick(network, interpreted);
  const std::vector<double> p = m.defaults();
  const size_t n = static_cast<size_t>(m->n_states), ny = static_cast<size_t>(m->n_outputs),
               nu = static_cast<size_t>(isd_model_n_inputs(&m.raw()));
  std::vector<double> cache(static_cast<size_t>(std::max(m->n_cache, 1))), A(n * n), B(n * nu), C(ny * n), D(ny * nu);
  for (auto _ : state) {
    benchmark::DoNotOptimize(m->prepare(p.data(), cache.data()));
    m->linear(p.data(), cache.data(), A.data(), B.data(), C.data(), D.data());
    benchmark::ClobberMemory();
  }
}

void linear_p(benchmark::State& state, const std::string& network, bool interpreted) {
  const isd::Model& m = pick(network, interpreted);
  const std::vector<double> p = m.defaults();
  const size_t n = static_cast<size_t>(m->n_states), ny = static_cast<size_t>(m->n_outputs),
               nu = static_cast<size_t>(isd_model_n_inputs(&m.raw())), np = p.size();
  std::vector<double> cache(static_cast<size_t>(std::max(m->n_cache, 1)));
  std::vector<double> dA(np * n * n), dB(np * n * nu), dC(np * ny * n), dD(np * ny * nu);
  m->prepare(p.data(), cache.data());
  for (auto _ : state) {
    m->linear_p(p.data(), cache.data(), dA.data(), dB.data(), dC.data(), dD.data());
    benchmark::ClobberMemory();
  }
}

void covariance(benchmark::State& state, const std::string& network, bool interpreted) {
  const isd::Model& m = pick(network, interpreted);
  const std::vector<double> p = m.defaults();
  const isd::sim::RoadSpec road;
  for (auto _ : state) benchmark::DoNotOptimize(isd::sim::rms_covariance(m, p, road));
}

const bool kRegistered = [] {
  for (const std::string network : {"series_isd", "nine_car"})
    for (const bool interp : {false, true}) {
      const std::string tag = network + (interp ? "/interpreted" : "/compiled");
      benchmark::RegisterBenchmark(("prepare_linear/" + tag).c_str(), prepare_linear, network, interp);
      benchmark::RegisterBenchmark(("linear_p/" + tag).c_str(), linear_p, network, interp);
      benchmark::RegisterBenchmark(("covariance_rms/" + tag).c_str(), covariance, network, interp);
    }
  return true;
}();

}  // namespace

BENCHMARK_MAIN();
