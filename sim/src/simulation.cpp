// The generic simulation driver (docs/analysis.md): fixed-step RK4 of the model's rhs under the
// held-noise road, scalar and batched (members innermost), with batch-means confidence intervals.
// Models that provide fused road kernels run through fused.cpp instead, with the same arithmetic.
#include "isd/sim/analysis.h"

#include "analysis_internal.hpp"
#include "isd/sim/inputs.h"
#include "isd/sim/signals.h"
#include "road_step.hpp"
#include "simulation_internal.hpp"
#include "white_velocity.hpp"

#include "isd/support/interrupt.h"
#include "isd/support/progress.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace isd::sim {
using namespace detail;

namespace detail {

bool plan_simulation(const Model& model, const RoadSpec& road, const SimOptions& o, SimPlan& plan, RmsResult& out) {
  if (!(o.dt_s > 0) || !(o.duration_s > 0) || !(o.transient_s >= 0) || !std::isfinite(o.duration_s) ||
      !std::isfinite(o.transient_s))
    throw std::invalid_argument("simulation: dt and duration must be positive and the transient non-negative");
  if (o.batches < 2) throw std::invalid_argument("simulation: batches must be >= 2 for a confidence interval");
  if (!(o.blowup > 0)) throw std::invalid_argument("simulation: blowup must be positive");
  // Below 1e-12 the local error test asks for less than a few ulps of the state; above 0.1 it
  // controls nothing.
  if (!(o.rtol >= 1e-12 && o.rtol <= 0.1)) throw std::invalid_argument("simulation: rtol must be in [1e-12, 0.1]");
  plan.a = road.pole();
  plan.g = road.gain();
  plan.h = o.dt_s;
  plan.wscale = 1.0 / std::sqrt(o.dt_s);
  const double steps_transient = std::round(o.transient_s / o.dt_s), steps = std::round(o.duration_s / o.dt_s);
  if (steps + steps_transient > static_cast<double>(o.max_steps)) {
    std::ostringstream os;
    os << "simulation of '" << model.name() << "' needs " << steps + steps_transient
       << " steps (transient + duration at dt = " << o.dt_s << " s), over the step budget max_steps = " << o.max_steps;
    out = failure(RmsMethod::Simulation, Status::Unsupported, os.str());
    return false;
  }
  plan.transient = static_cast<std::uint64_t>(steps_transient);
  plan.samples = static_cast<std::uint64_t>(steps);
  if (plan.samples < static_cast<std::uint64_t>(o.batches))
    throw std::invalid_argument("simulation: duration/dt gives fewer samples than batches");
  plan.batches = o.batches;
  NormalSource init(o.seed + detail::kInitialStateStream);
  // f0 = 0: q is a random walk (white velocity) with no stationary law; it starts at 0 with the
  // states at rest, the static response to q = 0 (only stationary outputs are admitted).
  plan.q0 = road.white_velocity() ? 0.0 : std::sqrt(road.stationary_variance()) * init();
  return true;
}

std::string state_name(const Model& model, int j) {
  return j < model.n_states() ? std::string(model->state_names[j]) : std::string("q (road)");
}

std::string divergence_message(const Model& model, int j, double value, double t, double transient) {
  std::ostringstream os;
  os << "simulation of '" << model.name() << "' diverged: state " << state_name(model, j) << " = " << value
     << " at t = " << t << " s";
  if (t <= transient) os << " (within the " << transient << " s transient)";
  return os.str();
}

RmsResult finish_scalar(const Model& model, const SimPlan& P, const std::vector<double>& bsum) {
  const int ny = model.n_outputs();
  RmsResult r;
  r.method = RmsMethod::Simulation;
  r.rms.resize(static_cast<size_t>(ny));
  r.ci95.resize(static_cast<size_t>(ny));
  const double tq = student_t_quantile(0.975, P.batches - 1);
  for (int oi = 0; oi < ny; ++oi)
    finish_rms(bsum.data() + static_cast<size_t>(oi) * static_cast<size_t>(P.batches), P.samples, P.batches, tq,
               r.rms[static_cast<size_t>(oi)], r.ci95[static_cast<size_t>(oi)]);
  mark_white_outputs(model, nullptr, r);
  return r;
}

}  // namespace detail

namespace {

constexpr std::size_t kNoiseBlock = 2048;

/// Storage for N states (N > 0: on the stack) or a run-time count (N = 0).
template <int N, int Width>
struct StateBuf {
  double v[N * Width];
  explicit StateBuf(int) {}
  double* data() { return v; }
};
template <int Width>
struct StateBuf<0, Width> {
  std::vector<double> v;
  explicit StateBuf(int n) : v(static_cast<size_t>(n) * Width) {}
  double* data() { return v.data(); }
};

/// One trajectory. bsum[o·B + b] accumulates y_o² of batch b. Returns false on divergence (message set).
template <int N>
bool run_scalar(const Model& model, const double* cache, const SimPlan& P, double blowup, std::uint64_t seed,
                std::vector<double>& bsum, std::string& message, Recorder* rec) {
  const int n = N > 0 ? N : model.n_states();
  const int ny = model.n_outputs();
  const auto rhs = model->rhs;
  const auto outputs = model->outputs;
  StateBuf<N, 6> buf(n);
  double* x = buf.data();
  double *k1 = x + n, *k2 = x + 2 * n, *k3 = x + 3 * n, *k4 = x + 4 * n, *xt = x + 5 * n;
  std::fill(x, x + n, 0.0);
  std::vector<double> y(static_cast<size_t>(ny));
  NormalSource src(seed);
  const double h = P.h, h2 = 0.5 * h, h6 = h / 6.0;
  const std::uint64_t total = P.transient + P.samples;
  const std::uint64_t B = static_cast<std::uint64_t>(P.batches);
  std::uint64_t batch = 0, next_boundary = P.samples / B;
  double q = P.q0;
  detail::RoadStages st;
  for (std::uint64_t i = 0; i < total; ++i) {
    if ((i & 0x3FFF) == 0) {
      support::throw_if_abandoned();  // Ctrl-C in Python (interrupt.h)
      support::report_progress(i, total);
    }
    detail::road_rk4(P.a, P.g * (P.wscale * src()), h, q, st);
    if (i >= P.transient) {
      const std::uint64_t k = i - P.transient;
      if (k == next_boundary) {
        ++batch;
        next_boundary = P.samples * (batch + 1) / B;
      }
      const double u[ISD_N_INPUTS] = {st.q[0], st.qd[0], 0.0};
      outputs(cache, x, u, y.data());
      double* bs = bsum.data() + batch;
      for (int o = 0; o < ny; ++o) bs[o * P.batches] += y[o] * y[o];
      if (rec != nullptr && k % static_cast<std::uint64_t>(rec->decimate) == 0) {
        rec->th->t.push_back(static_cast<double>(k) * h);
        rec->th->q.push_back(st.q[0]);
        for (int o = 0; o < ny; ++o) rec->th->y[o].push_back(y[o]);
      }
    }
    {
      const double u[ISD_N_INPUTS] = {st.q[0], st.qd[0], 0.0};
      rhs(cache, x, u, k1);
    }
    for (int j = 0; j < n; ++j) xt[j] = x[j] + h2 * k1[j];
    {
      const double u[ISD_N_INPUTS] = {st.q[1], st.qd[1], 0.0};
      rhs(cache, xt, u, k2);
    }
    for (int j = 0; j < n; ++j) xt[j] = x[j] + h2 * k2[j];
    {
      const double u[ISD_N_INPUTS] = {st.q[2], st.qd[2], 0.0};
      rhs(cache, xt, u, k3);
    }
    for (int j = 0; j < n; ++j) xt[j] = x[j] + h * k3[j];
    {
      const double u[ISD_N_INPUTS] = {st.q[3], st.qd[3], 0.0};
      rhs(cache, xt, u, k4);
    }
    bool bad = false;
    for (int j = 0; j < n; ++j) {
      x[j] += h6 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
      bad |= !(std::fabs(x[j]) <= blowup);  // also catches NaN
    }
    q = st.q_next;
    if (bad || !(std::fabs(q) <= blowup)) {
      int j = 0;
      while (j < n && std::fabs(x[j]) <= blowup) ++j;
      message = divergence_message(model, j, j < n ? x[j] : q, static_cast<double>(i + 1) * h,
                                   static_cast<double>(P.transient) * h);
      return false;
    }
  }
  return true;
}

RmsResult run_scalar_dispatch(const Model& model, const double* cache, const SimPlan& P, const SimOptions& o,
                              Recorder* rec) {
  const int ny = model.n_outputs();
  std::vector<double> bsum(static_cast<size_t>(ny) * static_cast<size_t>(P.batches), 0.0);
  std::string msg;
  // The state count fixed at compile time up to 8 (registers, unrolled loops), else run-time.
  using Run = bool (*)(const Model&, const double*, const SimPlan&, double, std::uint64_t, std::vector<double>&,
                       std::string&, Recorder*);
  constexpr Run kRuns[] = {run_scalar<0>, run_scalar<1>, run_scalar<2>, run_scalar<3>, run_scalar<4>,
                           run_scalar<5>, run_scalar<6>, run_scalar<7>, run_scalar<8>};
  const int n = model.n_states();
  const bool ok = kRuns[n >= 1 && n <= 8 ? n : 0](model, cache, P, o.blowup, o.seed, bsum, msg, rec);
  if (!ok) return failure(RmsMethod::Simulation, Status::Diverged, msg);
  return finish_scalar(model, P, bsum);
}

constexpr std::size_t kChunk = 64;

/// `cnt` trajectories on one road, structure of arrays: x[j·cnt + i]. Members that diverge get a
/// message, are zeroed and masked; the others go on, with exactly the arithmetic of run_scalar.
template <int N>
void run_batch(const Model& model, const double* cache, std::size_t cnt, const SimPlan& P, double blowup,
               std::uint64_t seed, std::vector<double>& bsum, std::vector<std::string>& message,
               std::vector<char>& alive) {
  const int n = N > 0 ? N : model.n_states();
  const int ny = model.n_outputs();
  const auto rhs = model->rhs_batch;
  const auto outputs = model->outputs_batch;
  const size_t nc = static_cast<size_t>(n) * cnt;
  std::vector<double> mem(6 * nc + static_cast<size_t>(ny) * cnt + 3 * cnt, 0.0);
  double* x = mem.data();
  double *k1 = x + nc, *k2 = x + 2 * nc, *k3 = x + 3 * nc, *k4 = x + 4 * nc, *xt = x + 5 * nc;
  double* y = x + 6 * nc;
  double* u = y + static_cast<size_t>(ny) * cnt;
  double noise[kNoiseBlock];
  NormalSource src(seed);
  const double h = P.h, h2 = 0.5 * h, h6 = h / 6.0;
  const std::uint64_t total = P.transient + P.samples;
  const std::uint64_t B = static_cast<std::uint64_t>(P.batches);
  std::uint64_t batch = 0, next_boundary = P.samples / B;
  double q = P.q0;
  detail::RoadStages st;
  std::size_t pos = kNoiseBlock;
  auto set_u = [&](int stage) {
    std::fill(u, u + cnt, st.q[stage]);
    std::fill(u + cnt, u + 2 * cnt, st.qd[stage]);
  };
  for (std::uint64_t i = 0; i < total; ++i) {
    if ((i & 0x3FFF) == 0) {
      support::throw_if_abandoned();
      support::report_progress(i, total);
    }
    if (pos == kNoiseBlock) {
      src.fill(noise, kNoiseBlock, P.wscale);
      pos = 0;
    }
    detail::road_rk4(P.a, P.g * noise[pos++], h, q, st);
    set_u(0);
    if (i >= P.transient) {
      const std::uint64_t k = i - P.transient;
      if (k == next_boundary) {
        ++batch;
        next_boundary = P.samples * (batch + 1) / B;
      }
      outputs(cnt, cache, x, u, y);
      for (size_t m = 0; m < cnt; ++m) {
        if (!alive[m]) continue;
        double* bs = bsum.data() + m * static_cast<size_t>(ny) * B + batch;
        for (int o = 0; o < ny; ++o)
          bs[o * P.batches] += y[static_cast<size_t>(o) * cnt + m] * y[static_cast<size_t>(o) * cnt + m];
      }
    }
    rhs(cnt, cache, x, u, k1);
    for (size_t j = 0; j < nc; ++j) xt[j] = x[j] + h2 * k1[j];
    set_u(1);
    rhs(cnt, cache, xt, u, k2);
    for (size_t j = 0; j < nc; ++j) xt[j] = x[j] + h2 * k2[j];
    set_u(2);
    rhs(cnt, cache, xt, u, k3);
    for (size_t j = 0; j < nc; ++j) xt[j] = x[j] + h * k3[j];
    set_u(3);
    rhs(cnt, cache, xt, u, k4);
    bool bad = false;
    for (size_t j = 0; j < nc; ++j) {
      x[j] += h6 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
      bad |= !(std::fabs(x[j]) <= blowup);
    }
    q = st.q_next;
    if (!(std::fabs(q) <= blowup)) {  // cannot happen for a validated road; kept for symmetry with run_scalar
      for (size_t m = 0; m < cnt; ++m)
        if (alive[m]) {
          alive[m] = 0;
          message[m] =
              divergence_message(model, n, q, static_cast<double>(i + 1) * h, static_cast<double>(P.transient) * h);
        }
      return;
    }
    if (bad) {
      for (size_t m = 0; m < cnt; ++m) {
        if (!alive[m]) continue;
        int j = 0;
        while (j < n && std::fabs(x[static_cast<size_t>(j) * cnt + m]) <= blowup) ++j;
        if (j == n) continue;
        alive[m] = 0;
        message[m] = divergence_message(model, j, x[static_cast<size_t>(j) * cnt + m], static_cast<double>(i + 1) * h,
                                        static_cast<double>(P.transient) * h);
        for (int jj = 0; jj < n; ++jj) x[static_cast<size_t>(jj) * cnt + m] = 0.0;  // masked from here on
      }
    }
  }
}

}  // namespace

RmsResult rms_simulation(const Model& model, const std::vector<double>& p, const RoadSpec& road,
                         const SimOptions& options) {
  if (road.signals) return rms_signals_simulation(model, p, road, *road.signals, options);  // isd/sim/signals.h
  if (several_inputs(model)) return rms_inputs_simulation(model, p, road, options);         // isd/sim/inputs.h
  check_sizes(model, p);
  road.validate();
  RmsResult out;
  if (!road_order_supported(model, RmsMethod::Simulation, out)) return out;
  SimPlan plan;
  if (!plan_simulation(model, road, options, plan, out)) return out;
  std::vector<double> cache(static_cast<size_t>(std::max(model->n_cache, 1)));
  if (!prepare_into(model, p.data(), cache.data(), RmsMethod::Simulation, out)) return out;
  // A linear network's stationary RMS exists only when the covariance method's test passes (an
  // undamped mode would give a "stationary" RMS that grows with the duration): analysis_internal.hpp.
  if (!stationary_spectrum(model, p.data(), cache.data(), RmsMethod::Simulation, out)) return out;
  if (road.white_velocity() &&
      !white_velocity_outputs_stationary(model, p.data(), cache.data(), RmsMethod::Simulation, out))
    return out;
  Integrator integrator = Integrator::Rk4;
  std::string note;
  if (!choose_integrator(model, p.data(), cache.data(), road, options, kCvodeNotBuilt, integrator, note, out))
    return out;
  if (integrator == Integrator::Cvode)
    out = run_scalar_cvode(model, p.data(), cache.data(), plan, options, nullptr);
  else if (model->simulate_road != nullptr)
    out = run_scalar_fused(model, cache.data(), plan, options);
  else
    out = run_scalar_dispatch(model, cache.data(), plan, options, nullptr);
  out.integrator = to_string(integrator);
  out.integrator_note = std::move(note);
  return out;
}

std::vector<RmsResult> rms_simulation_batch(const Model& model, const std::vector<std::vector<double>>& ps,
                                            const RoadSpec& road, const SimOptions& options) {
  for (const auto& p : ps) check_sizes(model, p);
  road.validate();
  std::vector<RmsResult> results(ps.size());
  if (several_inputs(model)) {  // one member at a time: no batched kernel for several inputs
    for (size_t i = 0; i < ps.size(); ++i) results[i] = rms_inputs_simulation(model, ps[i], road, options);
    return results;
  }
  RmsResult out;
  if (!road_order_supported(model, RmsMethod::Simulation, out)) {
    std::fill(results.begin(), results.end(), out);
    return results;
  }
  SimPlan plan;
  if (!plan_simulation(model, road, options, plan, out)) {
    std::fill(results.begin(), results.end(), out);
    return results;
  }
  const int n = model.n_states(), ny = model.n_outputs(), nk = std::max(model->n_cache, 1);
  // Admissible members that RK4 runs, in order, advanced together; the members that need CVODE run
  // one at a time (on the same road), the others are answered at once.
  std::vector<size_t> members;
  std::vector<double> one(static_cast<size_t>(nk));
  for (size_t i = 0; i < ps.size(); ++i) {
    Integrator integrator = Integrator::Rk4;
    std::string note;
    if (!prepare_into(model, ps[i].data(), one.data(), RmsMethod::Simulation, results[i]) ||
        !stationary_spectrum(model, ps[i].data(), one.data(), RmsMethod::Simulation, results[i]) ||
        (road.white_velocity() &&
         !white_velocity_outputs_stationary(model, ps[i].data(), one.data(), RmsMethod::Simulation, results[i])) ||
        !choose_integrator(model, ps[i].data(), one.data(), road, options, kCvodeNotBuilt, integrator, note,
                           results[i]))
      continue;
    if (integrator == Integrator::Cvode) {
      results[i] = run_scalar_cvode(model, ps[i].data(), one.data(), plan, options, nullptr);
    } else {
      members.push_back(i);
    }
    results[i].integrator = to_string(integrator);
    results[i].integrator_note = std::move(note);
  }
  const double tq = student_t_quantile(0.975, plan.batches - 1);
  for (size_t c0 = 0; c0 < members.size(); c0 += kChunk) {
    const size_t cnt = std::min(kChunk, members.size() - c0);
    std::vector<double> cache(static_cast<size_t>(nk) * cnt);
    for (size_t m = 0; m < cnt; ++m) {
      (void)model->prepare(ps[members[c0 + m]].data(), one.data());
      for (int k = 0; k < nk; ++k) cache[static_cast<size_t>(k) * cnt + m] = one[static_cast<size_t>(k)];
    }
    std::vector<double> bsum(cnt * static_cast<size_t>(ny) * static_cast<size_t>(plan.batches), 0.0);
    std::vector<std::string> msg(cnt);
    std::vector<char> alive(cnt, 1);
    if (model->simulate_road_batch != nullptr) {
      run_batch_fused(model, cache.data(), cnt, plan, options.blowup, options.seed, bsum, msg, alive);
    } else {
      switch (n) {
        case 4:
          run_batch<4>(model, cache.data(), cnt, plan, options.blowup, options.seed, bsum, msg, alive);
          break;
        case 5:
          run_batch<5>(model, cache.data(), cnt, plan, options.blowup, options.seed, bsum, msg, alive);
          break;
        default:
          run_batch<0>(model, cache.data(), cnt, plan, options.blowup, options.seed, bsum, msg, alive);
          break;
      }
    }
    for (size_t m = 0; m < cnt; ++m) {
      RmsResult& r = results[members[c0 + m]];
      r.method = RmsMethod::Simulation;
      if (!alive[m]) {
        r.status = Status::Diverged;
        r.message = msg[m];
        continue;
      }
      r.rms.resize(static_cast<size_t>(ny));
      r.ci95.resize(static_cast<size_t>(ny));
      for (int o = 0; o < ny; ++o)
        finish_rms(
            bsum.data() + (m * static_cast<size_t>(ny) + static_cast<size_t>(o)) * static_cast<size_t>(plan.batches),
            plan.samples, plan.batches, tq, r.rms[static_cast<size_t>(o)], r.ci95[static_cast<size_t>(o)]);
      mark_white_outputs(model, nullptr, r);
    }
  }
  return results;
}

TimeHistory simulate(const Model& model, const std::vector<double>& p, const RoadSpec& road, const SimOptions& options,
                     int decimate) {
  if (decimate < 1) throw std::invalid_argument("simulate: decimate must be >= 1");
  check_sizes(model, p);
  road.validate();
  TimeHistory th;
  if (road.signals) {  // q is the first input's signal; simulate_signals has them all
    SignalHistory h = simulate_signals(model, p, road, *road.signals, options, decimate);
    th.t = std::move(h.t);
    if (!h.inputs.empty()) th.q = std::move(h.inputs[0]);
    th.y = std::move(h.y);
    th.rms = std::move(h.rms);
    return th;
  }
  if (several_inputs(model)) {  // q is the first road's displacement; simulate_inputs has them all
    InputsHistory h = simulate_inputs(model, p, road, options, decimate);
    th.t = std::move(h.t);
    if (!h.roads.empty()) th.q = std::move(h.roads[0]);
    th.y = std::move(h.y);
    th.rms = std::move(h.rms);
    return th;
  }
  if (!road_order_supported(model, RmsMethod::Simulation, th.rms)) return th;
  SimPlan plan;
  if (!plan_simulation(model, road, options, plan, th.rms)) return th;
  std::vector<double> cache(static_cast<size_t>(std::max(model->n_cache, 1)));
  if (!prepare_into(model, p.data(), cache.data(), RmsMethod::Simulation, th.rms)) return th;
  if (road.white_velocity() &&
      !white_velocity_outputs_stationary(model, p.data(), cache.data(), RmsMethod::Simulation, th.rms))
    return th;
  Integrator integrator = Integrator::Rk4;
  std::string note;
  if (!choose_integrator(model, p.data(), cache.data(), road, options, kCvodeNotBuilt, integrator, note, th.rms))
    return th;
  const size_t keep = static_cast<size_t>((plan.samples + static_cast<std::uint64_t>(decimate) - 1) /
                                          static_cast<std::uint64_t>(decimate));
  th.t.reserve(keep);
  th.q.reserve(keep);
  th.y.assign(static_cast<size_t>(model.n_outputs()), {});
  for (auto& v : th.y) v.reserve(keep);
  Recorder rec{decimate, &th};
  th.rms = integrator == Integrator::Cvode ? run_scalar_cvode(model, p.data(), cache.data(), plan, options, &rec)
                                           : run_scalar_dispatch(model, cache.data(), plan, options, &rec);
  th.rms.integrator = to_string(integrator);
  th.rms.integrator_note = std::move(note);
  return th;
}

}  // namespace isd::sim
