// sim/src/signals_simulation.cpp — time simulation of a model under its signal inputs
// (isd/sim/signals.h, docs/inputs.md).
//
// The state is the model's x, every stochastic input's generator ξ (signals_internal.hpp; white
// noise held over each step of dt with variance S/dt, a delayed copy reading the same noise τ
// later) and, for a deterministic input of velocity or acceleration, the integrators that give
// the node's displacement (and velocity) from it. Fixed-step RK4; inside a step, every kink of a
// deterministic signal and every jump of a delayed held noise splits the step, so that no RK4
// stage straddles a discontinuity of what it integrates.
#include "isd/sim/signals.h"

#include "analysis_internal.hpp"
#include "isd/support/interrupt.h"
#include "isd/support/progress.h"
#include "signals_internal.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace isd::sim {
using namespace detail;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The highest derivative of a deterministic signal without an impulse (its value jumps: 0; its
/// slope jumps: 1; smooth: 2), counting its start at t = 0.
int smoothness(const SignalInput& in) {
  switch (in.kind) {
    case SignalKind::Step:
      return 0;
    case SignalKind::Harmonic:
      return std::fabs(std::sin(in.phase_rad)) < 1e-12 ? 1 : 0;
    case SignalKind::Bump:
    case SignalKind::Table:
    case SignalKind::Chirp:
      return 1;
    default:
      return 2;
  }
}

/// The instants (the input's own time) at which the signal or a derivative jumps.
std::vector<double> kinks(const SignalInput& in) {
  switch (in.kind) {
    case SignalKind::Step:
      return {in.at};
    case SignalKind::Bump:
      return {in.at, in.at + in.duration};
    case SignalKind::Chirp:
      return {in.duration};
    case SignalKind::Table:
      return in.table_t;
    default:
      return {};
  }
}

}  // namespace

void deterministic_signal(const SignalInput& in, double t, double out[3]) {
  out[0] = out[1] = out[2] = 0.0;
  switch (in.kind) {
    case SignalKind::Step:
      if (t >= in.at) out[0] = in.amplitude;
      return;
    case SignalKind::Bump: {
      if (t < in.at || t > in.at + in.duration) return;
      const double w = kPi / in.duration, th = w * (in.at == t ? 0.0 : t - in.at);
      out[0] = in.amplitude * std::sin(th);
      out[1] = in.amplitude * w * std::cos(th);
      out[2] = -in.amplitude * w * w * std::sin(th);
      return;
    }
    case SignalKind::Harmonic: {
      if (t < 0) return;
      const double w = 2 * kPi * in.frequency, th = w * t + in.phase_rad;
      out[0] = in.amplitude * std::sin(th);
      out[1] = in.amplitude * w * std::cos(th);
      out[2] = -in.amplitude * w * w * std::sin(th);
      return;
    }
    case SignalKind::Chirp: {
      if (t < 0 || t > in.duration) return;
      const double k = (in.f_to - in.f_from) / in.duration;
      const double th = 2 * kPi * (in.f_from * t + 0.5 * k * t * t), d1 = 2 * kPi * (in.f_from + k * t),
                   d2 = 2 * kPi * k;
      out[0] = in.amplitude * std::sin(th);
      out[1] = in.amplitude * std::cos(th) * d1;
      out[2] = in.amplitude * (-std::sin(th) * d1 * d1 + std::cos(th) * d2);
      return;
    }
    case SignalKind::Table: {
      const std::vector<double>& x = in.table_t;
      const std::vector<double>& v = in.table_v;
      if (t <= x.front()) {
        out[0] = v.front();
        return;
      }
      if (t > x.back() * (1 + 1e-12) + 1e-12)
        throw std::out_of_range("the run reaches t = " + std::to_string(t) + " s, beyond the last sample of input '" +
                                in.name + "' (" + std::to_string(x.back()) + " s)");
      const size_t j =
          std::min<size_t>(static_cast<size_t>(std::upper_bound(x.begin(), x.end(), t) - x.begin()), x.size() - 1);
      const double s = (v[j] - v[j - 1]) / (x[j] - x[j - 1]);
      out[0] = v[j - 1] + s * (t - x[j - 1]);
      out[1] = s;
      return;
    }
    default:
      throw std::invalid_argument("input '" + in.name + "' is stochastic: no deterministic signal");
  }
}

SignalHistory simulate_signals(const Model& model, const std::vector<double>& p, const RoadSpec& road,
                               const InputSet& set, const SimOptions& o, int decimate) {
  SignalHistory out;
  RmsResult& r = out.rms;
  r.method = RmsMethod::Simulation;
  r.integrator = "rk4";
  const auto fail = [&](Status s, const std::string& why) {
    r.status = s;
    r.message = why;
    return out;
  };
  if (o.integrator == Integrator::Cvode)
    return fail(Status::Unsupported, "CVODE does not run signal inputs yet: use --integrator rk4 (or auto)");
  if (!(o.dt_s > 0) || !(o.duration_s > 0) || !(o.transient_s >= 0))
    throw std::invalid_argument("simulation: dt and duration must be positive, the transient non-negative");
  Prepared pr;
  try {
    pr = prepare(model, p);
  } catch (const InadmissibleError& e) {
    return fail(Status::Inadmissible, e.what());
  }
  const int n = model.n_states(), ny = model.n_outputs(), nu = isd_model_n_inputs(&model.raw());
  const bool stochastic = set.any_stochastic();
  const double h = o.dt_s, transient = stochastic ? o.transient_s : 0.0;
  const auto transient_steps = static_cast<std::uint64_t>(std::llround(transient / h));
  const auto samples = static_cast<std::uint64_t>(std::llround(o.duration_s / h));
  if (samples < 2) throw std::invalid_argument("simulation: the duration holds fewer than two steps of dt");
  if (transient_steps + samples > o.max_steps)
    return fail(Status::Unsupported, "the run needs " + std::to_string(transient_steps + samples) +
                                         " steps, above the budget of " + std::to_string(o.max_steps));
  std::vector<Generator> gens;
  std::vector<NoiseSource> sources;
  build_generators(set, road, gens, sources);
  // Which derivatives of each input the network uses (B or D at the linearisation).
  std::vector<double> A(static_cast<size_t>(n * n)), B(static_cast<size_t>(n * nu)), C(static_cast<size_t>(ny * n)),
      D(static_cast<size_t>(ny * nu));
  model->linear(pr.p.data(), pr.cache.data(), A.data(), B.data(), C.data(), D.data());
  const auto used = [&](int col) {
    for (int i = 0; i < n; ++i)
      if (B[static_cast<size_t>(i * nu + col)] != 0) return true;
    for (int i = 0; i < ny; ++i)
      if (D[static_cast<size_t>(i * nu + col)] != 0) return true;
    return false;
  };
  // Deterministic inputs: their integrators, and the derivatives they must have.
  struct Det {
    int input, root, r, offset;
  };
  std::vector<Det> dets;
  int nz = n;
  std::vector<int> gen_offset;
  for (const Generator& g : gens) gen_offset.push_back(nz), nz += g.states();
  for (size_t i = 0; i < set.inputs.size(); ++i) {
    const int ri = set.root(static_cast<int>(i));
    const SignalInput& root = set.inputs[static_cast<size_t>(ri)];
    if (root.stochastic()) continue;
    const SignalInput& in = set.inputs[i];
    const int rq = in.quantity == 3 ? 0 : in.quantity;
    if (in.quantity != 3)
      for (int k = rq + 1; k < 3; ++k)
        if (k - rq > smoothness(root) && used(input_column(model, in, k)))
          return fail(Status::Unsupported,
                      "the network uses the " + std::string(k == 1 ? "velocity" : "acceleration") + " of node '" +
                          in.node + "', which under input '" + in.name + "' (" +
                          (root.kind == SignalKind::Step ? "a step" : "a signal whose slope jumps") +
                          ") is an impulse: drive the node by a smoother signal or a higher quantity");
    dets.push_back({static_cast<int>(i), ri, rq, nz});
    nz += rq;
  }
  for (const Generator& g : gens)
    for (int k = 0; k < 3; ++k)
      if (!g.defined[k] && used(input_column(model, set.inputs[static_cast<size_t>(g.input)], k)))
        return fail(Status::Unsupported, "the network uses a derivative of white noise (input '" +
                                             set.inputs[static_cast<size_t>(g.input)].name + "')");
  // A table must cover the run.
  for (const Det& d : dets) {
    const SignalInput& root = set.inputs[static_cast<size_t>(d.root)];
    const double tau = set.inputs[static_cast<size_t>(d.input)].delay;
    if (root.kind == SignalKind::Table && root.table_t.back() + tau < o.duration_s * (1 - 1e-12))
      throw std::invalid_argument("the run of " + std::to_string(o.duration_s) +
                                  " s is longer than the table of input '" + root.name + "', whose last sample is at " +
                                  std::to_string(root.table_t.back() + tau) + " s");
  }
  // Breakpoints in simulation time (the deterministic time is t − transient − τ).
  std::vector<double> breaks;
  for (const Det& d : dets) {
    const double tau = set.inputs[static_cast<size_t>(d.input)].delay;
    for (double k : kinks(set.inputs[static_cast<size_t>(d.root)])) breaks.push_back(k + tau + transient);
  }
  std::sort(breaks.begin(), breaks.end());
  std::vector<double> noise_frac;  // per generator: where in a step its held noise jumps (0: at the grid)
  for (const Generator& g : gens) {
    const double tau = set.inputs[static_cast<size_t>(g.input)].delay;
    double f = std::fmod(tau, h);
    if (f < 1e-9 * h || f > h * (1 - 1e-9)) f = 0;
    noise_frac.push_back(f);
  }
  // Noise: per source its stream, one variate per step (from the start of the run).
  const std::uint64_t total = transient_steps + samples;
  std::vector<std::vector<double>> w(sources.size());
  for (size_t s = 0; s < sources.size(); ++s) {
    NormalSource src(o.seed + static_cast<std::uint64_t>(s) * 0xD1B54A32D192ED03ULL);
    w[s].resize(total);
    src.fill(w[s].data(), total, std::sqrt(sources[s].intensity / h));
  }
  const auto held = [&](size_t gi, double t) {
    const Generator& g = gens[gi];
    const double tt = t - set.inputs[static_cast<size_t>(g.input)].delay;
    if (tt < 0) return 0.0;
    const auto k = static_cast<std::uint64_t>(std::floor(tt / h + 1e-9));
    return k < total ? w[static_cast<size_t>(g.source)][k] : 0.0;
  };
  std::vector<double> u(static_cast<size_t>(nu)), wg(gens.size());
  std::vector<double> sig(set.inputs.size());
  // u and the signals at time t, the held noise wg already chosen.
  const auto inputs_at = [&](double t, const double* z) {
    std::fill(u.begin(), u.end(), 0.0);
    for (size_t gi = 0; gi < gens.size(); ++gi) {
      const Generator& g = gens[gi];
      const SignalInput& in = set.inputs[static_cast<size_t>(g.input)];
      const double* xi = z + gen_offset[gi];
      const int kmax = in.quantity == 3 ? 0 : 2;
      for (int k = 0; k <= kmax; ++k) {
        if (!g.defined[k]) continue;
        double v = g.dg(k) * wg[gi];
        for (int j = 0; j < g.states(); ++j) v += g.Cg(k, j) * xi[j];
        u[static_cast<size_t>(input_column(model, in, k))] += v;
        if (k == (in.quantity == 3 ? 0 : in.quantity)) sig[static_cast<size_t>(g.input)] = v;
      }
    }
    for (const Det& d : dets) {
      const SignalInput& in = set.inputs[static_cast<size_t>(d.input)];
      double f[3];
      deterministic_signal(set.inputs[static_cast<size_t>(d.root)], t - transient - in.delay, f);
      sig[static_cast<size_t>(d.input)] = f[0];
      if (in.quantity == 3) {
        u[static_cast<size_t>(input_column(model, in, 0))] += f[0];
        continue;
      }
      for (int k = 0; k < 3; ++k) {
        const double v = k < d.r ? z[d.offset + k] : f[k - d.r];
        u[static_cast<size_t>(input_column(model, in, k))] += v;
      }
    }
  };
  std::vector<double> dz(static_cast<size_t>(nz));
  const auto rhs = [&](double t, const double* z, double* out_dz) {
    inputs_at(t, z);
    model->rhs(pr.cache.data(), z, u.data(), out_dz);
    for (size_t gi = 0; gi < gens.size(); ++gi) {
      const Generator& g = gens[gi];
      const int N = g.states(), off = gen_offset[gi];
      for (int i = 0; i < N; ++i) {
        double v = i == N - 1 ? wg[gi] : 0.0;
        for (int j = 0; j < N; ++j) v += g.Ag(i, j) * z[off + j];
        out_dz[off + i] = v;
      }
    }
    for (const Det& d : dets) {
      if (d.r == 0) continue;
      const SignalInput& in = set.inputs[static_cast<size_t>(d.input)];
      double f[3];
      deterministic_signal(set.inputs[static_cast<size_t>(d.root)], t - transient - in.delay, f);
      for (int k = 0; k < d.r; ++k) out_dz[d.offset + k] = k + 1 < d.r ? z[d.offset + k + 1] : f[0];
    }
  };
  std::vector<double> z(static_cast<size_t>(nz), 0.0), k1(z), k2(z), k3(z), k4(z), zs(z), y(static_cast<size_t>(ny));
  const auto rk4 = [&](double ta, double tb) {
    const double hh = tb - ta;
    if (!(hh > 0)) return;
    for (size_t gi = 0; gi < gens.size(); ++gi) wg[gi] = held(gi, 0.5 * (ta + tb));
    // The signals are read just inside the sub-step at its ends: a kink at ta or tb is seen from
    // the side this sub-step lies on (the right limit at ta, the left limit at tb).
    const double eps = 1e-9 * hh;
    rhs(ta + eps, z.data(), k1.data());
    for (int i = 0; i < nz; ++i)
      zs[static_cast<size_t>(i)] = z[static_cast<size_t>(i)] + 0.5 * hh * k1[static_cast<size_t>(i)];
    rhs(ta + 0.5 * hh, zs.data(), k2.data());
    for (int i = 0; i < nz; ++i)
      zs[static_cast<size_t>(i)] = z[static_cast<size_t>(i)] + 0.5 * hh * k2[static_cast<size_t>(i)];
    rhs(ta + 0.5 * hh, zs.data(), k3.data());
    for (int i = 0; i < nz; ++i)
      zs[static_cast<size_t>(i)] = z[static_cast<size_t>(i)] + hh * k3[static_cast<size_t>(i)];
    rhs(tb - eps, zs.data(), k4.data());
    for (int i = 0; i < nz; ++i)
      z[static_cast<size_t>(i)] += hh / 6 *
                                   (k1[static_cast<size_t>(i)] + 2 * k2[static_cast<size_t>(i)] +
                                    2 * k3[static_cast<size_t>(i)] + k4[static_cast<size_t>(i)]);
  };
  const int nb = std::max(2, o.batches);
  std::vector<double> bsum(static_cast<size_t>(ny * nb), 0.0), sum2(static_cast<size_t>(ny), 0.0),
      sum4(static_cast<size_t>(ny), 0.0);
  out.peak.assign(static_cast<size_t>(ny), 0.0);
  out.y.assign(static_cast<size_t>(ny), {});
  out.inputs.assign(set.inputs.size(), {});
  size_t next_break = 0;
  std::vector<double> cuts;
  try {
    for (std::uint64_t step = 0; step < total; ++step) {
      if ((step & 0x3FFF) == 0) {
        support::throw_if_abandoned();
        support::report_progress(step, total);
      }
      const double ta = static_cast<double>(step) * h, tb = static_cast<double>(step + 1) * h;
      if (step >= transient_steps) {  // record at the start of the step
        for (size_t gi = 0; gi < gens.size(); ++gi)
          wg[gi] = held(gi, ta + 0.5 * h * (noise_frac[gi] > 0 ? noise_frac[gi] / h : 1.0));
        inputs_at(ta + 1e-9 * h, z.data());  // the right limit at a kink, as the step that follows
        model->outputs(pr.cache.data(), z.data(), u.data(), y.data());
        const std::uint64_t k = step - transient_steps;
        const int b = static_cast<int>(k * static_cast<std::uint64_t>(nb) / samples);
        for (int j = 0; j < ny; ++j) {
          const double v = y[static_cast<size_t>(j)], v2 = v * v;
          bsum[static_cast<size_t>(j * nb + b)] += v2;
          sum2[static_cast<size_t>(j)] += v2;
          sum4[static_cast<size_t>(j)] += v2 * v2;
          out.peak[static_cast<size_t>(j)] = std::max(out.peak[static_cast<size_t>(j)], std::fabs(v));
        }
        if (decimate > 0 && k % static_cast<std::uint64_t>(decimate) == 0) {
          out.t.push_back(ta - transient);
          for (int j = 0; j < ny; ++j) out.y[static_cast<size_t>(j)].push_back(y[static_cast<size_t>(j)]);
          for (size_t i = 0; i < set.inputs.size(); ++i) out.inputs[i].push_back(sig[i]);
        }
      }
      cuts.clear();
      while (next_break < breaks.size() && breaks[next_break] < tb) {
        if (breaks[next_break] > ta + 1e-10 * h) cuts.push_back(breaks[next_break]);
        ++next_break;
      }
      for (double f : noise_frac)
        if (f > 0) cuts.push_back(ta + f);
      std::sort(cuts.begin(), cuts.end());
      double t0 = ta;
      for (double c : cuts) {
        if (c - t0 < 1e-10 * h || tb - c < 1e-10 * h) continue;  // on the grid already
        rk4(t0, c);
        t0 = c;
      }
      rk4(t0, tb);
      for (int i = 0; i < nz; ++i)
        if (!std::isfinite(z[static_cast<size_t>(i)]) || std::fabs(z[static_cast<size_t>(i)]) > o.blowup) {
          const std::string what =
              i < n ? "state " + std::string(model->state_names[i]) : std::string("a state of an input's generator");
          return fail(Status::Diverged, "simulation of '" + model.name() + "' diverged: " + what +
                                            " at t = " + std::to_string(tb - transient) + " s");
        }
    }
  } catch (const std::out_of_range& e) {
    throw std::invalid_argument(e.what());
  }
  r.rms.assign(static_cast<size_t>(ny), 0.0);
  out.vdv.assign(static_cast<size_t>(ny), 0.0);
  out.mean_square.assign(static_cast<size_t>(ny), 0.0);
  for (int j = 0; j < ny; ++j) {
    out.mean_square[static_cast<size_t>(j)] = sum2[static_cast<size_t>(j)] / static_cast<double>(samples);
    out.vdv[static_cast<size_t>(j)] = std::pow(sum4[static_cast<size_t>(j)] * h, 0.25);
    r.rms[static_cast<size_t>(j)] = std::sqrt(out.mean_square[static_cast<size_t>(j)]);
  }
  if (stochastic) {
    r.ci95.assign(static_cast<size_t>(ny), 0.0);
    const double tq = student_t_quantile(0.975, nb - 1);
    for (int j = 0; j < ny; ++j)
      finish_rms(bsum.data() + static_cast<size_t>(j * nb), samples, nb, tq, r.rms[static_cast<size_t>(j)],
                 r.ci95[static_cast<size_t>(j)]);
    // The same test as the covariance: a non-stationary output's "RMS" over a run is no estimate.
    const std::vector<std::string> why = nonstationary_outputs(model, p, road, set);
    bool any = false;
    for (int j = 0; j < ny; ++j)
      if (!why[static_cast<size_t>(j)].empty()) {
        r.rms[static_cast<size_t>(j)] = r.ci95[static_cast<size_t>(j)] = kNaN;
        any = true;
      }
    if (any) r.refused = why;
    if (set.any_deterministic())
      r.notes.push_back("the RMS is over this run of every input, stochastic and deterministic together");
  }
  return out;
}

RmsResult rms_signals_simulation(const Model& model, const std::vector<double>& p, const RoadSpec& road,
                                 const InputSet& inputs, const SimOptions& options) {
  return simulate_signals(model, p, road, inputs, options, 0).rms;
}

}  // namespace isd::sim
