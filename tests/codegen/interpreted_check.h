// The interpreted model table (isd/codegen/interpreted.h) against a compiled one of the same
// network: every table function and the linear answers built on them (covariance RMS and its
// gradient, frequency responses, H∞ norms) at seeded random parameter points.
#pragma once

#include "check.h"
#include "isd/codegen/interpreted.h"
#include "isd/sim/analysis.h"
#include "isd/sim/freq.h"
#include "isd/sim/hinf.h"
#include "isd/sim/inputs.h"
#include "isd/synth/compose.h"
#include "isd/synth/derive_linear.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace isd::codegen::test {

/// A shipped network or example, parsed, its slots filled, derived without transfer functions.
inline isd::synth::DerivedModel derive_with_fills(const std::string& path,
                                                  const std::vector<std::pair<std::string, std::string>>& fills) {
  isd::synth::Network net = isd::synth::parse_network_file(path);
  isd::synth::fill_slots(net, fills);
  return isd::synth::derive_linear(net);
}

/// |got − want| ≤ rel·max|want| entrywise (normwise: a response that cancels to a small value at
/// some frequency inherits the rounding of its largest terms, not of its own size).
inline void expect_normwise(const std::vector<double>& got, const std::vector<double>& want, double rel,
                            const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  double scale = 0;
  for (double w : want) scale = std::max(scale, std::fabs(w));
  for (size_t i = 0; i < got.size(); ++i)
    EXPECT_LE(std::fabs(got[i] - want[i]), rel * scale + 1e-300)
        << what << "[" << i << "]: got " << got[i] << ", want " << want[i];
}

inline void expect_same_answer(const sim::RmsResult& got, const sim::RmsResult& want, double rel,
                               const std::string& what) {
  ASSERT_EQ(sim::to_string(got.status), sim::to_string(want.status))
      << what << ": " << got.message << " / " << want.message;
  ASSERT_EQ(got.rms.size(), want.rms.size()) << what;
  for (size_t o = 0; o < want.rms.size(); ++o) {
    if (!std::isfinite(want.rms[o])) {
      EXPECT_EQ(std::isnan(got.rms[o]), std::isnan(want.rms[o])) << what << " output " << o;
      continue;
    }
    EXPECT_LE(std::fabs(got.rms[o] - want.rms[o]), rel * std::fabs(want.rms[o])) << what << " output " << o;
  }
}

/// `interp` (interpreted_model(dm)) against `compiled` (dm emitted and compiled, or its built-in
/// table) at `trials` random points: A, B, C, D to 1e-12 and their parameter derivatives to 1e-10, f and h,
/// the delays and force intensities, then the covariance RMS (1e-12) and its gradient, the linear
/// frequency responses and PSD-free responses of several inputs (1e-12 normwise), H∞ (1e-10).
inline void compare_interpreted(const isd::synth::DerivedModel& dm, const isd::Model& compiled,
                                const isd::Model& interp, unsigned seed, int trials = 3) {
  const isd_model& c = compiled.raw();
  const isd_model& m = interp.raw();
  ASSERT_EQ(m.n_states, c.n_states);
  ASSERT_EQ(m.n_params, c.n_params);
  ASSERT_EQ(m.n_outputs, c.n_outputs);
  ASSERT_EQ(isd_model_n_inputs(&m), isd_model_n_inputs(&c));
  EXPECT_EQ(m.input_order, c.input_order);
  EXPECT_EQ(m.is_nonlinear, c.is_nonlinear);
  EXPECT_EQ(m.n_roads, c.n_roads);
  EXPECT_EQ(m.n_tracks, c.n_tracks);
  EXPECT_EQ(m.n_forces, c.n_forces);
  EXPECT_EQ(m.n_reasons, c.n_reasons);
  for (int i = 0; i < c.n_params; ++i) EXPECT_STREQ(m.param_names[i], c.param_names[i]);
  for (int o = 0; o < c.n_outputs; ++o) {
    EXPECT_STREQ(m.output_names[o], c.output_names[o]);
    EXPECT_EQ(m.output_input_order[o], c.output_input_order[o]);
  }
  for (int r = 0; r < c.n_roads; ++r) {
    EXPECT_STREQ(m.road_nodes[r], c.road_nodes[r]);
    EXPECT_EQ(m.road_track[r], c.road_track[r]);
  }
  for (int k = 0; k < c.n_reasons; ++k) EXPECT_STREQ(m.reasons[k], c.reasons[k]);

  const size_t n = static_cast<size_t>(c.n_states), ny = static_cast<size_t>(c.n_outputs),
               np = static_cast<size_t>(c.n_params), nu = static_cast<size_t>(isd_model_n_inputs(&c));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int t = 0; t < trials; ++t) {
    const std::string at = dm.name + " trial " + std::to_string(t);
    const Point pt = random_point(dm, rng);
    std::vector<double> x(n), u(nu);
    for (double& v : x) v = 0.05 * U(rng);
    for (double& v : u) v = 0.05 * U(rng);
    std::vector<double> cc(static_cast<size_t>(std::max(c.n_cache, 1))), cm(static_cast<size_t>(m.n_cache));
    const int rc = c.prepare(pt.p.data(), cc.data());
    ASSERT_EQ(m.prepare(pt.p.data(), cm.data()), rc) << at;
    if (rc != 0) continue;

    auto lin = [&](const isd_model& t_, const std::vector<double>& cache) {
      std::vector<double> A(n * n), B(n * nu), C(ny * n), D(ny * nu);
      t_.linear(pt.p.data(), cache.data(), A.data(), B.data(), C.data(), D.data());
      std::vector<double> all = A;
      for (const auto* v : {&B, &C, &D}) all.insert(all.end(), v->begin(), v->end());
      return all;
    };
    expect_close(lin(m, cm), lin(c, cc), 1e-12, at + " linear A|B|C|D");
    auto lin_p = [&](const isd_model& t_, const std::vector<double>& cache) {
      std::vector<double> dA(np * n * n), dB(np * n * nu), dC(np * ny * n), dD(np * ny * nu);
      t_.linear_p(pt.p.data(), cache.data(), dA.data(), dB.data(), dC.data(), dD.data());
      std::vector<double> all = dA;
      for (const auto* v : {&dB, &dC, &dD}) all.insert(all.end(), v->begin(), v->end());
      return all;
    };
    {
      // Per parameter and matrix, normwise at 1e-10: the tape's forward mode carries the rounding of
      // an entry's terms into its derivative where the emitter's symbolic diff cancels them first
      // (∂/∂a of a product with (a − l), say), so an entry much smaller than its terms differs at
      // ~1e-16 of the terms' size.
      const std::vector<double> gi = lin_p(m, cm), gc = lin_p(c, cc);
      const size_t sizes[4] = {n * n, n * nu, ny * n, ny * nu};
      size_t offset = 0;
      for (const size_t size : sizes) {
        for (size_t k = 0; k < np; ++k) {
          const auto from = static_cast<std::ptrdiff_t>(offset + k * size);
          expect_normwise({gi.begin() + from, gi.begin() + from + static_cast<std::ptrdiff_t>(size)},
                          {gc.begin() + from, gc.begin() + from + static_cast<std::ptrdiff_t>(size)}, 1e-10,
                          at + " linear_p by " + c.param_names[k]);
        }
        offset += np * size;
      }
    }
    auto f_h = [&](const isd_model& t_, const std::vector<double>& cache) {
      std::vector<double> f(n), y(ny);
      t_.rhs(cache.data(), x.data(), u.data(), f.data());
      t_.outputs(cache.data(), x.data(), u.data(), y.data());
      f.insert(f.end(), y.begin(), y.end());
      return f;
    };
    expect_close(f_h(m, cm), f_h(c, cc), 1e-12, at + " rhs|outputs");
    // The Jacobians at (x, u), row by row: an entry that is zero in exact arithmetic is rounding
    // noise of its row's size (jac_p's columns scaled by their parameters, p_k·∂f_i/∂p_k).
    using JacFn = void (*)(const double*, const double*, const double*, const double*, double*);
    auto jac_rows = [&](JacFn fi, JacFn fc, size_t rows, size_t cols, const std::vector<double>* scale,
                        const std::string& what) {
      std::vector<double> Ji(rows * cols), Jc(rows * cols);
      fi(pt.p.data(), cm.data(), x.data(), u.data(), Ji.data());
      fc(pt.p.data(), cc.data(), x.data(), u.data(), Jc.data());
      for (size_t r = 0; r < rows; ++r) {
        std::vector<double> gi, gc;
        for (size_t k = 0; k < cols; ++k) {
          const double w = scale ? (*scale)[k] : 1.0;
          gi.push_back(Ji[r * cols + k] * w), gc.push_back(Jc[r * cols + k] * w);
        }
        expect_normwise(gi, gc, 1e-12, at + " " + what + " row " + std::to_string(r));
      }
    };
    jac_rows(m.jac_x, c.jac_x, n, n, nullptr, "jac_x");
    jac_rows(m.jac_u, c.jac_u, n, nu, nullptr, "jac_u");
    jac_rows(m.jac_p, c.jac_p, n, np, &pt.p, "jac_p");
    jac_rows(m.out_jac_x, c.out_jac_x, ny, n, nullptr, "out_jac_x");
    jac_rows(m.out_jac_u, c.out_jac_u, ny, nu, nullptr, "out_jac_u");
    if (c.n_roads > 0) {
      expect_close(sim::road_delays(interp, pt.p, 17.0), sim::road_delays(compiled, pt.p, 17.0), 1e-12,
                   at + " road delays");
      expect_close(sim::force_intensities(interp, pt.p), sim::force_intensities(compiled, pt.p), 1e-12,
                   at + " force intensities");
    }

    // A network whose only inputs are `input` statements (no road, n_forces > 0) is analysed with
    // its signals (road.signals, docs/inputs.md), which the table-level checks above cover; the
    // analyses below drive the one-road or several-input tables.
    if (c.n_roads == 0 && c.n_forces > 0) continue;
    const sim::RoadSpec road;
    expect_same_answer(sim::rms_covariance(interp, pt.p, road), sim::rms_covariance(compiled, pt.p, road), 1e-12,
                       at + " covariance RMS");
    if (c.n_roads == 0 && c.n_forces == 0) {  // one road (the gradient of several inputs: their own tests)
      const sim::RmsGradient gi = sim::rms_covariance_gradient(interp, pt.p, road);
      const sim::RmsGradient gc = sim::rms_covariance_gradient(compiled, pt.p, road);
      expect_same_answer(gi.value, gc.value, 1e-12, at + " covariance RMS (gradient's value)");
      ASSERT_EQ(gi.d_rms.size(), gc.d_rms.size()) << at;
      // Per output, in the units of the RMS (p_k·∂rms/∂p_k): a derivative that is zero in exact
      // arithmetic (eps with k3 = 0) is rounding noise of the others' size in either table.
      for (size_t o = 0; o < ny; ++o) {
        double scale = 0;
        for (size_t k = 0; k < np; ++k)
          if (std::isfinite(gc.d_rms[o * np + k])) scale = std::max(scale, std::fabs(gc.d_rms[o * np + k] * pt.p[k]));
        for (size_t k = 0; k < np; ++k) {
          const double want = gc.d_rms[o * np + k], got = gi.d_rms[o * np + k];
          if (!std::isfinite(want)) {
            EXPECT_FALSE(std::isfinite(got)) << at << " d_rms[" << o << ", " << k << "]";
            continue;
          }
          EXPECT_LE(std::fabs((got - want) * pt.p[k]), 1e-10 * std::fabs(want * pt.p[k]) + 1e-10 * scale)
              << at << " d_rms[" << o << ", " << k << "]: " << got << " vs " << want;
        }
      }
    }

    std::vector<double> f_hz;
    for (int i = 0; i < 25; ++i) f_hz.push_back(0.1 * std::pow(300.0, i / 24.0));  // 0.1 … 30 Hz
    if (c.n_roads == 0) {
      const sim::FreqResult fi = sim::freq_response(interp, pt.p, f_hz, sim::FreqMethod::Linear);
      const sim::FreqResult fc = sim::freq_response(compiled, pt.p, f_hz, sim::FreqMethod::Linear);
      ASSERT_EQ(sim::to_string(fi.status), sim::to_string(fc.status)) << at;
      for (size_t o = 0; o < fc.magnitude.size(); ++o)
        expect_normwise(fi.magnitude[o], fc.magnitude[o], 1e-12, at + " |H| of output " + std::to_string(o));
    } else {
      const sim::InputResponses ri = sim::input_responses(interp, pt.p, road, f_hz);
      const sim::InputResponses rc_ = sim::input_responses(compiled, pt.p, road, f_hz);
      ASSERT_EQ(ri.h.size(), rc_.h.size()) << at;
      for (size_t k = 0; k < rc_.h.size(); ++k)
        for (size_t o = 0; o < rc_.h[k].size(); ++o) {
          std::vector<double> gi, gc;
          for (size_t i = 0; i < f_hz.size(); ++i) {
            gi.push_back(ri.h[k][o][i].real()), gi.push_back(ri.h[k][o][i].imag());
            gc.push_back(rc_.h[k][o][i].real()), gc.push_back(rc_.h[k][o][i].imag());
          }
          expect_normwise(gi, gc, 1e-12, at + " H of channel " + std::to_string(k) + ", output " + std::to_string(o));
        }
    }

    const std::vector<std::string> channels = sim::hinf_input_names(compiled);
    const int input = channels.size() > 1 ? 0 : -1;
    sim::HinfOptions ho;
    ho.tolerance = 1e-12;
    const sim::HinfResult hi = sim::hinf(interp, pt.p, input, road, ho);
    const sim::HinfResult hc = sim::hinf(compiled, pt.p, input, road, ho);
    ASSERT_EQ(sim::to_string(hi.status), sim::to_string(hc.status)) << at << ": " << hi.message;
    for (size_t o = 0; o < hc.value.size(); ++o) {
      if (!std::isfinite(hc.value[o])) continue;
      EXPECT_LE(std::fabs(hi.value[o] - hc.value[o]), 1e-10 * std::fabs(hc.value[o])) << at << " H∞ output " << o;
    }
  }
}

}  // namespace isd::codegen::test
