// tests/synth/synth_test_util.h — helpers shared by the synth tests.
#pragma once

#include "isd/synth/derive.h"

#include <gtest/gtest.h>

#include <complex>
#include <random>
#include <stdexcept>
#include <string>

namespace isd::synth::test {

inline std::string network_path(const std::string& name) { return std::string(ISD_NETWORKS_DIR) + "/" + name + ".isd"; }

inline const GiNaC::symbol& param(const Network& net, const std::string& name) {
  const Param* p = net.find_param(name);
  if (!p) throw std::invalid_argument("no parameter " + name);
  return p->symbol;
}

inline const GiNaC::symbol& state(const DerivedModel& m, const std::string& name) {
  for (size_t i = 0; i < m.state_names.size(); ++i)
    if (m.state_names[i] == name) return m.states[i];
  throw std::invalid_argument("no state " + name);
}

inline size_t state_index(const DerivedModel& m, const std::string& name) {
  for (size_t i = 0; i < m.state_names.size(); ++i)
    if (m.state_names[i] == name) return i;
  throw std::invalid_argument("no state " + name);
}

inline size_t output_index(const DerivedModel& m, const std::string& name) {
  for (size_t i = 0; i < m.output_names.size(); ++i)
    if (m.output_names[i] == name) return i;
  throw std::invalid_argument("no output " + name);
}

/// Complex value of e with the substitutions in `vals` (all symbols must be covered).
inline std::complex<double> eval_complex(const GiNaC::ex& e, const GiNaC::exmap& vals) {
  const GiNaC::ex v = e.subs(vals).evalf();
  if (!GiNaC::is_a<GiNaC::numeric>(v)) throw std::runtime_error("not a number");
  const GiNaC::numeric& n = GiNaC::ex_to<GiNaC::numeric>(v);
  return {n.real().to_double(), n.imag().to_double()};
}

/// A random point s = σ + iω with σ in [−1, 1], ω in [0.2, 60] (seeded by the caller's engine).
inline GiNaC::ex random_s(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> re(-1, 1), im(0.2, 60);
  return GiNaC::numeric(re(rng)) + GiNaC::numeric(im(rng)) * GiNaC::I;
}

/// Each parameter at its default times a random factor in [0.5, 2] (zero defaults become 0.5..2).
inline GiNaC::exmap random_params(const Network& net, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> f(0.5, 2);
  GiNaC::exmap m;
  for (const Param& p : net.params) m[p.symbol] = GiNaC::numeric((p.value != 0 ? p.value : 1.0) * f(rng));
  return m;
}

inline void expect_close(std::complex<double> a, std::complex<double> b, double rel = 1e-9) {
  EXPECT_LE(std::abs(a - b), rel * std::max(std::abs(a), std::abs(b)) + 1e-300) << a << " vs " << b;
}

}  // namespace isd::synth::test
