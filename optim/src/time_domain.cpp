// The time-domain measures of a design problem (isd/optim/time_domain.h): the plan of the run
// every evaluation makes, and one evaluation through sim::simulate_signals.
#include "isd/optim/time_domain.h"

#include "isd/sim/modes.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace isd::optim {

namespace {

std::string num(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

/// The eigenvalues of the linearisation at p (empty when p is refused or there are no states).
std::vector<std::complex<double>> spectrum(const Model& model, const std::vector<double>& p) {
  const int n = model.n_states(), ny = model.n_outputs(), nu = isd_model_n_inputs(&model.raw());
  if (n == 0) return {};
  Prepared pr;
  try {
    pr = prepare(model, p);
  } catch (const InadmissibleError&) {
    return {};
  }
  std::vector<double> A(static_cast<size_t>(n * n)), B(static_cast<size_t>(n * nu)), C(static_cast<size_t>(ny * n)),
      D(static_cast<size_t>(ny * nu));
  model->linear(pr.p.data(), pr.cache.data(), A.data(), B.data(), C.data(), D.data());
  return sim::eigenvalues(A, n);
}

/// The slowest decay rate (smallest −Re λ over the damped eigenvalues) and the largest |λ| of the
/// linearisation at p; NaN where there is none.
std::pair<double, double> decay_range(const Model& model, const std::vector<double>& p) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double slow = INFINITY, fast = 0;
  for (const auto& l : spectrum(model, p)) {
    fast = std::max(fast, std::abs(l));
    if (l.real() < -1e-9 * std::max(1.0, std::abs(l))) slow = std::min(slow, -l.real());
  }
  return {std::isfinite(slow) ? slow : nan, fast > 0 ? fast : nan};
}

}  // namespace

sim::InputSet deterministic_inputs(const sim::InputSet& set) {
  sim::InputSet out;
  std::vector<int> index(set.inputs.size(), -1);
  for (size_t i = 0; i < set.inputs.size(); ++i) {
    if (set.inputs[static_cast<size_t>(set.root(static_cast<int>(i)))].stochastic()) continue;
    index[i] = static_cast<int>(out.inputs.size());
    out.inputs.push_back(set.inputs[i]);
  }
  // A `same` refers to its input by index: renumber into the kept ones (a deterministic chain keeps
  // every link, since each link's root is the chain's root).
  for (sim::SignalInput& in : out.inputs)
    if (in.kind == sim::SignalKind::Same) in.same = index[static_cast<size_t>(in.same)];
  return out;
}

TimeDomainPlan plan_time_domain(const Model& model, const std::vector<double>& p, const sim::RoadSpec& road,
                                const TimeDomainOptions& o) {
  TimeDomainPlan plan;
  if (road.signals) plan.inputs = deterministic_inputs(*road.signals);
  if (plan.inputs.inputs.empty())
    throw std::invalid_argument(
        "the time-domain measures peak(), vdv() and mean_square() are over the deterministic "
        "inputs (step, bump, harmonic, chirp, table, or same of one), and network '" +
        model.name() + "' has none (docs/inputs.md)");
  // The events: where each input's last kink lies, its shortest feature, and the tables' ends.
  double end = 0, feature = INFINITY, table_end = INFINITY;
  for (const sim::SignalInput& in : plan.inputs.inputs) {
    const sim::SignalInput& r =
        plan.inputs.inputs[static_cast<size_t>(plan.inputs.root(static_cast<int>(&in - plan.inputs.inputs.data())))];
    const double tau = in.delay;
    switch (r.kind) {
      case sim::SignalKind::Step:
        end = std::max(end, r.at + tau);
        break;
      case sim::SignalKind::Bump:
        end = std::max(end, r.at + r.duration + tau);
        feature = std::min(feature, r.duration);
        break;
      case sim::SignalKind::Harmonic:  // no end: 20 periods count as the event
        end = std::max(end, 20.0 / r.frequency + tau);
        feature = std::min(feature, 1.0 / r.frequency);
        break;
      case sim::SignalKind::Chirp:
        end = std::max(end, r.duration + tau);
        feature = std::min(feature, 1.0 / std::max(r.f_from, r.f_to));
        break;
      case sim::SignalKind::Table:
        if (!r.table_t.empty()) table_end = std::min(table_end, r.table_t.back() + tau);
        break;
      default:
        break;
    }
  }
  const auto [slow, fast] = decay_range(model, p);
  std::ostringstream how;
  if (o.duration_s) {
    if (!(std::isfinite(*o.duration_s) && *o.duration_s > 0))
      throw std::invalid_argument("--duration must be positive and finite");
    plan.duration_s = *o.duration_s;
    how << "T = " << num(plan.duration_s) << " s (--duration)";
  } else if (std::isfinite(table_end)) {
    plan.duration_s = table_end;
    how << "T = " << num(plan.duration_s) << " s (the end of the shortest table)";
  } else {
    const double settle = std::clamp(std::isfinite(slow) ? 5.0 / slow : 30.0, 0.5, 30.0);
    plan.duration_s = end + settle;
    how << "T = " << num(plan.duration_s) << " s (the last event ends at " << num(end) << " s, plus " << num(settle)
        << " s of settling: 5 time constants of the starting design's slowest mode, within 0.5 s to 30 s)";
  }
  if (o.dt_s) {
    if (!(std::isfinite(*o.dt_s) && *o.dt_s > 0)) throw std::invalid_argument("--dt must be positive and finite");
    plan.dt_s = *o.dt_s;
    how << ", dt = " << num(plan.dt_s) << " s (--dt)";
  } else {
    double dt = 1e-3;
    if (std::isfinite(fast)) dt = std::min(dt, 0.1 / fast);
    if (std::isfinite(feature)) dt = std::min(dt, feature / 50.0);
    plan.dt_s = dt;
    how << ", dt = " << num(plan.dt_s)
        << " s (min of 1 ms, 0.1/|lambda|max of the starting design and the shortest signal feature/50)";
  }
  const double steps = plan.duration_s / plan.dt_s;
  if (steps < 2)
    throw std::invalid_argument("the time-domain run of " + num(plan.duration_s) + " s holds fewer than two steps of " +
                                num(plan.dt_s) + " s");
  if (steps > kMaxTimeDomainSteps)
    throw std::invalid_argument("the time-domain measures need " + num(steps) + " steps per evaluation (" + how.str() +
                                "), above the budget of " + num(kMaxTimeDomainSteps) +
                                ": shorten --duration or raise --dt");
  plan.how = how.str();
  return plan;
}

TimeDomainMeasures time_domain_measures(const Model& model, const std::vector<double>& p, const sim::RoadSpec& road,
                                        const TimeDomainPlan& plan) {
  TimeDomainMeasures m;
  try {
    // A growing mode makes the measures depend on T alone (a finite number for a design that has
    // no bounded response): unstable, as the RMS analyses say. Marginal modes (a free body) are run.
    for (const auto& l : spectrum(model, p))
      if (l.real() > 1e-9 * std::max(1.0, std::abs(l))) {
        m.status = sim::Status::Unstable;
        m.message = "the linearisation has a growing mode (eigenvalue " + num(l.real()) +
                    (l.imag() < 0 ? " - " : " + ") + num(std::fabs(l.imag())) + "i 1/s)";
        return m;
      }
    // RK4 at a step above its stability limit would give a finite, wrong trajectory: refuse it by name.
    const sim::Rk4Stability st = sim::rk4_stable_dt(model, p, road);
    if (plan.dt_s > st.max_dt) {
      m.status = sim::Status::Unsupported;
      m.reason = "step-too-large";
      m.message = "RK4 is unstable at dt = " + num(plan.dt_s) +
                  " s for this design (fastest mode |lambda| = " + num(std::abs(st.fastest)) + " 1/s, limit " +
                  num(st.max_dt) + " s)";
      return m;
    }
    sim::SimOptions so;
    so.duration_s = plan.duration_s;
    so.dt_s = plan.dt_s;
    so.transient_s = 0;
    so.integrator = sim::Integrator::Rk4;
    so.max_steps = static_cast<std::uint64_t>(kMaxTimeDomainSteps) + 2;
    const sim::SignalHistory h = sim::simulate_signals(model, p, road, plan.inputs, so, 0);
    if (!h.rms.ok()) {
      m.status = h.rms.status;
      m.message = h.rms.message;
      m.reason = h.rms.reason;
      return m;
    }
    m.peak = h.peak;
    m.vdv = h.vdv;
    m.mean_square = h.mean_square;
    for (const auto* v : {&m.peak, &m.vdv, &m.mean_square})
      for (double x : *v)
        if (!std::isfinite(x)) {
          m.status = sim::Status::Diverged;
          m.message = "a time-domain measure is not finite";
          return m;
        }
  } catch (const std::exception& e) {
    m.status = sim::Status::Inadmissible;
    m.message = e.what();
  }
  return m;
}

}  // namespace isd::optim
