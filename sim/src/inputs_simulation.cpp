// sim/src/inputs_simulation.cpp — time simulation of a model with several inputs (isd/sim/inputs.h):
// every track's held-noise profile integrated by the road's own RK4 step (road_step.hpp), a history
// buffer of its RK4 stage values from which each road reads its delayed profile, and the force
// inputs held over each step.
#include "analysis_internal.hpp"
#include "isd/sim/inputs.h"
#include "road_step.hpp"
#include "simulation_internal.hpp"

#include "isd/support/interrupt.h"
#include "isd/support/progress.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace isd::sim {
using namespace detail;

namespace {

/// Seed of stream `k` (0: the first track, which uses the seed itself as a single road does; then
/// the other tracks, then the forces): distinct odd offsets keep the mt19937_64 streams apart.
std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t k) { return seed + k * 0xD1B54A32D192ED03ULL; }

RmsResult run(const Model& model, const std::vector<double>& p, const RoadSpec& road, const SimOptions& options,
              InputsHistory* rec, int decimate) {
  check_sizes(model, p);
  road.validate();
  RmsResult out;
  out.method = RmsMethod::Simulation;
  if (!road_order_supported(model, RmsMethod::Simulation, out)) return out;
  if (road.white_velocity())
    return failure(RmsMethod::Simulation, Status::Unsupported,
                   "f0 = 0 (white road velocity) is not supported for a network of several inputs yet");
  SimPlan plan;
  if (!plan_simulation(model, road, options, plan, out)) return out;
  std::vector<double> cache(static_cast<size_t>(std::max(model->n_cache, 1)));
  if (!prepare_into(model, p.data(), cache.data(), RmsMethod::Simulation, out)) return out;
  if (!stationary_spectrum(model, p.data(), cache.data(), RmsMethod::Simulation, out))
    return out;  // the covariance method's test: no "stationary" RMS of an undamped design
  // CVODE does not take several inputs yet (the delayed roads read RK4's stage history).
  static constexpr const char* kSeveralInputsNoCvode = "a network of several inputs is RK4 only";
  Integrator integrator = Integrator::Rk4;
  std::string note;
  if (!choose_integrator(model, p.data(), cache.data(), road, options, kSeveralInputsNoCvode, integrator, note, out))
    return out;
  const int n = model.n_states(), ny = model.n_outputs(), nr = model->n_roads, nf = model->n_forces,
            nt = model->n_tracks, nu = isd_model_n_inputs(&model.raw());
  const std::vector<double> tau = road_delays(model, p, road.speed_m_per_s);
  const std::vector<double> intensity = force_intensities(model, p);
  const double h = plan.h;
  // Road i reads its track's stage s of step k − K_i with weight 1 − f_i and of step k − K_i − 1
  // with weight f_i (τ_i = (K_i + f_i)·dt): exact when τ_i is a multiple of dt.
  std::vector<std::int64_t> K(static_cast<size_t>(nr));
  std::vector<double> frac(static_cast<size_t>(nr));
  std::int64_t kmax = 0;
  for (int i = 0; i < nr; ++i) {
    const double d = tau[static_cast<size_t>(i)] / h;
    if (!(d >= 0) || !std::isfinite(d))
      return failure(RmsMethod::Simulation, Status::Inadmissible,
                     "design not admissible for '" + model.name() + "': the delay of road '" + model->road_nodes[i] +
                         "' is not finite and non-negative");
    double whole = std::floor(d + 1e-9);  // a delay within rounding of a multiple of dt is one
    double f = d - whole;
    if (f < 1e-9) f = 0;
    K[static_cast<size_t>(i)] = static_cast<std::int64_t>(whole);
    frac[static_cast<size_t>(i)] = f;
    kmax = std::max(kmax, K[static_cast<size_t>(i)] + (f > 0 ? 1 : 0));
  }
  for (int k = 0; k < nf; ++k)
    if (!(intensity[static_cast<size_t>(k)] >= 0) || !std::isfinite(intensity[static_cast<size_t>(k)]))
      return failure(RmsMethod::Simulation, Status::Inadmissible,
                     "design not admissible for '" + model.name() + "': the intensity of force '" +
                         model->force_names[k] + "' is not finite and non-negative");
  // Streams: per track its noise and its stationary q(0); per force its noise.
  std::vector<NormalSource> noise, init;
  std::vector<double> q(static_cast<size_t>(nt));
  for (int t = 0; t < nt; ++t) {
    noise.emplace_back(stream_seed(options.seed, static_cast<std::uint64_t>(t)));
    init.emplace_back(stream_seed(options.seed, static_cast<std::uint64_t>(t)) + kInitialStateStream);
    q[static_cast<size_t>(t)] = std::sqrt(road.stationary_variance()) * init.back()();
  }
  for (int k = 0; k < nf; ++k) noise.emplace_back(stream_seed(options.seed, static_cast<std::uint64_t>(nt + k)));
  const std::int64_t ring = kmax + 2;
  std::vector<RoadStages> hist(static_cast<size_t>(ring * nt));
  // The road runs kmax steps ahead before the vehicle starts, so every delayed value exists.
  const std::uint64_t lead = static_cast<std::uint64_t>(kmax), total = lead + plan.transient + plan.samples;
  std::vector<double> x(static_cast<size_t>(n), 0.0), k1(x), k2(x), k3(x), k4(x), xs(x), y(static_cast<size_t>(ny));
  std::vector<double> u(static_cast<size_t>(4 * nu), 0.0), force(static_cast<size_t>(nf));
  std::vector<double> bsum(static_cast<size_t>(ny * plan.batches), 0.0);
  const double fscale = 1.0 / std::sqrt(h);
  std::uint64_t sample = 0;
  int batch = 0;
  std::uint64_t batch_end = plan.samples / static_cast<std::uint64_t>(plan.batches);
  for (std::uint64_t step = 0; step < total; ++step) {
    if ((step & 0x3FFF) == 0) {
      support::throw_if_abandoned();  // Ctrl-C in Python (interrupt.h)
      support::report_progress(step, total);
    }
    for (int t = 0; t < nt; ++t) {
      const double w = noise[static_cast<size_t>(t)]() * plan.wscale;
      RoadStages& st = hist[static_cast<size_t>((static_cast<std::int64_t>(step) % ring) * nt + t)];
      road_rk4(plan.a, plan.g * w, h, q[static_cast<size_t>(t)], st);
      q[static_cast<size_t>(t)] = st.q_next;
      if (!std::isfinite(st.q_next) || std::fabs(st.q_next) > options.blowup) {
        out = failure(RmsMethod::Simulation, Status::Diverged,
                      "simulation of '" + model.name() + "' diverged: the road of track '" + model->track_names[t] +
                          "' left the bounds");
        return out;
      }
    }
    for (int k = 0; k < nf; ++k)
      force[static_cast<size_t>(k)] =
          std::sqrt(intensity[static_cast<size_t>(k)]) * fscale * noise[static_cast<size_t>(nt + k)]();
    if (step < lead) continue;
    // The inputs at the four RK4 stages.
    for (int s = 0; s < 4; ++s) {
      double* us = u.data() + static_cast<size_t>(s * nu);
      for (int i = 0; i < nr; ++i) {
        const int t = model->road_track[i];
        const std::int64_t at = static_cast<std::int64_t>(step) - K[static_cast<size_t>(i)];
        const RoadStages& a0 = hist[static_cast<size_t>((at % ring) * nt + t)];
        double qv = a0.q[s], qdv = a0.qd[s];
        if (frac[static_cast<size_t>(i)] > 0) {
          const RoadStages& a1 = hist[static_cast<size_t>(((at - 1) % ring) * nt + t)];
          const double f = frac[static_cast<size_t>(i)];
          qv = (1 - f) * qv + f * a1.q[s];
          qdv = (1 - f) * qdv + f * a1.qd[s];
        }
        us[3 * i] = qv;
        us[3 * i + 1] = qdv;
        us[3 * i + 2] = 0.0;
      }
      for (int k = 0; k < nf; ++k) us[3 * nr + k] = force[static_cast<size_t>(k)];
    }
    const std::uint64_t vstep = step - lead;
    if (vstep >= plan.transient) {
      model->outputs(cache.data(), x.data(), u.data(), y.data());
      for (int o = 0; o < ny; ++o) bsum[static_cast<size_t>(o * plan.batches + batch)] += y[o] * y[o];
      if (rec && sample % static_cast<std::uint64_t>(decimate) == 0) {
        rec->t.push_back(static_cast<double>(sample) * h);
        for (int i = 0; i < nr; ++i) rec->roads[static_cast<size_t>(i)].push_back(u[static_cast<size_t>(3 * i)]);
        for (int o = 0; o < ny; ++o) rec->y[static_cast<size_t>(o)].push_back(y[o]);
      }
      ++sample;
      if (sample == batch_end && batch + 1 < plan.batches) {
        ++batch;
        batch_end = plan.samples * static_cast<std::uint64_t>(batch + 1) / static_cast<std::uint64_t>(plan.batches);
      }
    }
    model->rhs(cache.data(), x.data(), u.data(), k1.data());
    for (int j = 0; j < n; ++j) xs[j] = x[j] + 0.5 * h * k1[j];
    model->rhs(cache.data(), xs.data(), u.data() + nu, k2.data());
    for (int j = 0; j < n; ++j) xs[j] = x[j] + 0.5 * h * k2[j];
    model->rhs(cache.data(), xs.data(), u.data() + 2 * nu, k3.data());
    for (int j = 0; j < n; ++j) xs[j] = x[j] + h * k3[j];
    model->rhs(cache.data(), xs.data(), u.data() + 3 * nu, k4.data());
    for (int j = 0; j < n; ++j) {
      x[j] += (h / 6.0) * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
      if (!std::isfinite(x[j]) || std::fabs(x[j]) > options.blowup) {
        out = failure(RmsMethod::Simulation, Status::Diverged,
                      divergence_message(model, j, x[j], static_cast<double>(vstep + 1) * h,
                                         static_cast<double>(plan.transient) * h));
        return out;
      }
    }
  }
  out = finish_scalar(model, plan, bsum);
  // Outputs reading a white input directly (a force, or a road's q̇) have no finite RMS.
  const std::vector<double> zero_x(static_cast<size_t>(n), 0.0);
  std::vector<double> J(static_cast<size_t>(ny * nu));
  std::vector<double> u0(static_cast<size_t>(nu), 0.0);
  model->out_jac_u(p.data(), cache.data(), zero_x.data(), u0.data(), J.data());
  for (int o = 0; o < ny; ++o) {
    bool white = model->output_input_order[o] >= 1;
    for (int k = 0; k < nf; ++k) white = white || J[static_cast<size_t>(o * nu + 3 * nr + k)] != 0;
    if (!white) continue;
    out.rms[static_cast<size_t>(o)] = std::numeric_limits<double>::infinity();
    out.ci95[static_cast<size_t>(o)] = std::numeric_limits<double>::infinity();
    out.notes.push_back(std::string(model->output_names[o]) +
                        " depends directly on a white-noise input (a force or a road velocity): infinite RMS");
  }
  bool interpolated = false;
  for (double f : frac) interpolated = interpolated || f > 0;
  if (interpolated)
    out.notes.push_back("a road delay is not a multiple of dt: its profile is interpolated linearly between steps");
  out.integrator = to_string(integrator);
  out.integrator_note = std::move(note);
  return out;
}

}  // namespace

RmsResult rms_inputs_simulation(const Model& model, const std::vector<double>& p, const RoadSpec& road,
                                const SimOptions& options) {
  return run(model, p, road, options, nullptr, 1);
}

InputsHistory simulate_inputs(const Model& model, const std::vector<double>& p, const RoadSpec& road,
                              const SimOptions& options, int decimate) {
  if (decimate < 1) throw std::invalid_argument("simulate: decimate must be >= 1");
  InputsHistory h;
  h.roads.assign(static_cast<size_t>(std::max(model->n_roads, 0)), {});
  h.y.assign(static_cast<size_t>(model.n_outputs()), {});
  h.rms = run(model, p, road, options, &h, decimate);
  if (!h.rms.ok()) h.t.clear(), h.y.assign(h.y.size(), {}), h.roads.assign(h.roads.size(), {});
  return h;
}

}  // namespace isd::sim
