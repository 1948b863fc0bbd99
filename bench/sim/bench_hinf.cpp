// Speed of the H∞ norm (issue #31): hinf_siso on a 10- and a 40-state model. Targets ≤ 0.2 ms and
// ≤ 10 ms; the counters report the Hamiltonian eigenvalue solves (size 2n) and the frequency-
// response evaluations of one call. Two families: a lightly damped chain of n/2 masses (force on
// the first, displacement of the last: n/2 resonances, the hard case) and a random stable model
// (seeded).
#include "isd/sim/hinf.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

namespace {

struct Ss {
  int n;
  std::vector<double> A, b, c;
};

/// m = 1, k = 1, c = 0.02 between neighbours and from the first mass to ground.
Ss chain(int n) {
  const int N = n / 2;
  Ss s{n, std::vector<double>(static_cast<size_t>(n * n), 0.0), std::vector<double>(static_cast<size_t>(n), 0.0),
       std::vector<double>(static_cast<size_t>(n), 0.0)};
  auto a = [&](int i, int j) -> double& { return s.A[static_cast<size_t>(i * n + j)]; };
  const double k = 1, c = 0.02;
  for (int i = 0; i < N; ++i) {
    a(i, N + i) = 1;  // ẋ_i = v_i
    // springs/dampers to i − 1 (ground for i = 0) and i + 1
    for (int j : {i - 1, i + 1}) {
      if (j >= N) continue;
      a(N + i, i) -= k;
      a(N + i, N + i) -= c;
      if (j >= 0) a(N + i, j) += k, a(N + i, N + j) += c;
    }
  }
  s.b[static_cast<size_t>(N)] = 1;      // force on the first mass
  s.c[static_cast<size_t>(N - 1)] = 1;  // displacement of the last
  return s;
}

Ss random_stable(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 1);
  Ss s{n, std::vector<double>(static_cast<size_t>(n * n)), std::vector<double>(static_cast<size_t>(n)),
       std::vector<double>(static_cast<size_t>(n))};
  for (auto& v : s.A) v = g(rng) / std::sqrt(n);
  for (auto& v : s.b) v = g(rng);
  for (auto& v : s.c) v = g(rng);
  for (int i = 0; i < n; ++i) s.A[static_cast<size_t>(i * n + i)] -= 1.2;  // spectrum of A/√n ≈ the unit disc, shifted
  return s;
}

void run(benchmark::State& state, const Ss& s) {
  isd::sim::HinfSiso last;
  for (auto _ : state) {
    last = isd::sim::hinf_siso(s.n, s.A.data(), s.b.data(), s.c.data(), 0.0);
    benchmark::DoNotOptimize(last.value);
  }
  if (!last.ok) state.SkipWithError(last.why.c_str());
  state.counters["eigen_solves"] = last.eigen_solves;
  state.counters["evaluations"] = last.evaluations;
}

void BM_HinfChain(benchmark::State& state) { run(state, chain(static_cast<int>(state.range(0)))); }
void BM_HinfRandom(benchmark::State& state) { run(state, random_stable(static_cast<int>(state.range(0)), 31)); }

BENCHMARK(BM_HinfChain)->Arg(10)->Arg(40)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_HinfRandom)->Arg(10)->Arg(40)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
