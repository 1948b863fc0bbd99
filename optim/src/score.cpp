// Scoring a design: the paper's J, infeasibility, engineering constraints, parallel population scoring.
#include "isd/optim/optimize.h"

#include "isd/support/interrupt.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace isd::optim {

namespace {


bool finite_positive(double v) { return std::isfinite(v) && v > 0.0; }

// The status-specific part of an infeasible score: the GA should prefer designs that at least
// exist and are stable to ones the model refuses outright.
double infeasible_score(sim::Status s) {
  switch (s) {
    case sim::Status::Diverged: return kInfeasibleScore + 1.0;
    case sim::Status::Unstable: return kInfeasibleScore + 2.0;
    case sim::Status::Unsupported: return kInfeasibleScore + 3.0;
    case sim::Status::Inadmissible: return kInfeasibleScore + 4.0;
    case sim::Status::Ok: break;
  }
  return kInfeasibleScore + 5.0;
}

// A relative violation, capped so that k1 = 0 (infinite static deflection) still scores finitely.
double capped(double v) { return std::isfinite(v) ? std::min(v, 2.0) : 2.0; }

}  // namespace

// One stop flag for the whole process (isd_support), set by the CLI's signal handler.
void request_stop() noexcept { support::request_stop(); }
void clear_stop() noexcept { support::clear_stop(); }
bool stop_requested() noexcept { return support::stop_requested(); }

Objective paper_objective_from_ratios(double r_ba, double r_sws, double r_dtl, const Weights& w) {
  Objective o;
  o.J1 = w.w1 * r_ba + w.w2 * r_sws;
  o.J2 = r_dtl;
  o.worse_than_passive = r_ba > 1.0 || r_sws > 1.0 || r_dtl > 1.0;
  o.penalty = o.worse_than_passive ? w.penalty : 0.0;
  o.J = w.w1 * o.J1 + w.w2 * o.J2 + o.penalty;
  return o;
}

Objective paper_objective(const std::vector<double>& rms, const std::vector<double>& passive, const Weights& w) {
  if (rms.size() != 3 || passive.size() != 3)
    throw std::invalid_argument("paper_objective: need 3 RMS values (BA, SWS, DTL) and 3 passive values");
  for (double p : passive)
    if (!finite_positive(p)) throw std::invalid_argument("paper_objective: passive RMS must be positive and finite");
  return paper_objective_from_ratios(rms[0] / passive[0], rms[1] / passive[1], rms[2] / passive[2], w);
}

std::vector<DesignVariable> variables_from_model_bounds(const Model& model) {
  std::vector<DesignVariable> out;
  for (int i = 0; i < model.n_params(); ++i) {
    const double lo = model->param_lo[i], hi = model->param_hi[i];
    if (std::isnan(lo) || std::isnan(hi)) continue;
    out.push_back({model->param_names[i], i, lo, hi});
  }
  return out;
}

DesignVariable make_variable(const Model& model, const std::string& name, double lo, double hi) {
  const int i = model.param_index(name);
  if (i < 0) throw std::invalid_argument("model '" + model.name() + "' has no parameter '" + name + "'");
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo <= hi))
    throw std::invalid_argument("design variable '" + name + "': bounds must be finite with lo <= hi");
  return {name, i, lo, hi};
}

Scorer::Scorer(DesignProblem problem) : problem_(std::move(problem)) {
  const DesignProblem& P = problem_;
  if (!P.model.valid()) throw std::invalid_argument("design problem: no model");
  if (static_cast<int>(P.base_params.size()) != P.model.n_params())
    throw std::invalid_argument("design problem: model '" + P.model.name() + "' takes " +
                                std::to_string(P.model.n_params()) + " parameters, base vector has " +
                                std::to_string(P.base_params.size()));
  if (P.variables.empty()) throw std::invalid_argument("design problem: no design variables");
  for (const auto& v : P.variables) {
    if (v.index < 0 || v.index >= P.model.n_params())
      throw std::invalid_argument("design variable '" + v.name + "': index out of range");
    if (!(std::isfinite(v.lo) && std::isfinite(v.hi) && v.lo <= v.hi))
      throw std::invalid_argument("design variable '" + v.name + "': bounds must be finite with lo <= hi");
  }
  if (P.outputs.size() != 3) throw std::invalid_argument("design problem: exactly 3 scored outputs (BA, SWS, DTL)");
  for (const auto& name : P.outputs) {
    const int k = P.model.output_index(name);
    if (k < 0) throw std::invalid_argument("model '" + P.model.name() + "' has no output '" + name + "'");
    out_idx_.push_back(k);
  }
  if (P.constraints.max_static_deflection_m || P.constraints.min_body_frequency_hz)
    if (P.model.param_index("m1") < 0 || P.model.param_index("k1") < 0)
      throw std::invalid_argument("constraints on static deflection / body frequency need parameters m1 and k1");
  P.road.validate();

  if (P.baseline_rms) {
    baseline_ = *P.baseline_rms;
  } else {
    if (!P.baseline_model.valid())
      throw std::invalid_argument("design problem: give baseline_rms or a baseline model (e.g. the passive network)");
    const auto r = sim::rms(P.baseline_model, P.baseline_params.empty() ? P.baseline_model.defaults() : P.baseline_params,
                            P.road, P.method, P.sim, P.eql);
    if (!r.ok())
      throw std::runtime_error("baseline '" + P.baseline_model.name() + "' cannot be evaluated: " + r.message);
    for (const auto& name : P.outputs) {
      const int k = P.baseline_model.output_index(name);
      if (k < 0) throw std::invalid_argument("baseline model has no output '" + name + "'");
      baseline_.push_back(r.rms[static_cast<size_t>(k)]);
    }
  }
  if (baseline_.size() != 3) throw std::invalid_argument("baseline RMS needs 3 values (BA, SWS, DTL)");
  for (size_t k = 0; k < 3; ++k)
    if (!finite_positive(baseline_[k]))
      throw std::runtime_error("baseline RMS of " + P.outputs[k] + " is not positive and finite");
}

std::vector<double> Scorer::params(const std::vector<double>& x) const {
  std::vector<double> p = problem_.base_params;
  const size_t n = std::min(x.size(), problem_.variables.size());
  for (size_t i = 0; i < n; ++i) p[static_cast<size_t>(problem_.variables[i].index)] = x[i];
  return p;
}

Score Scorer::finish(const std::vector<double>& x, const sim::RmsResult& r) const {
  Score s;
  s.status = r.status;
  s.message = r.message;
  if (r.ok()) {
    for (size_t k = 0; k < 3; ++k) {
      const size_t o = static_cast<size_t>(out_idx_[k]);
      const double v = o < r.rms.size() ? r.rms[o] : NAN;
      if (!std::isfinite(v) || v < 0.0) {
        s.status = sim::Status::Diverged;
        s.message = "RMS of " + problem_.outputs[k] + " is not finite";
        break;
      }
      s.rms.push_back(v);
      if (o < r.ci95.size()) s.ci95.push_back(r.ci95[o]);
    }
  }
  if (!s.feasible()) {
    s.rms.clear();
    s.ci95.clear();
    s.J = infeasible_score(s.status);
    return s;
  }
  for (size_t k = 0; k < 3; ++k) s.ratios.push_back(s.rms[k] / baseline_[k]);
  s.parts = paper_objective_from_ratios(s.ratios[0], s.ratios[1], s.ratios[2], problem_.weights);

  const Constraints& c = problem_.constraints;
  if (c.any()) {
    const std::vector<double> p = params(x);
    double pen = 0.0;
    auto add = [&](double violation) {
      if (violation > 0.0) pen += problem_.weights.penalty * (1.0 + capped(violation));
    };
    if (c.max_static_deflection_m || c.min_body_frequency_hz) {
      const double m1 = p[static_cast<size_t>(problem_.model.param_index("m1"))];
      const double k1 = p[static_cast<size_t>(problem_.model.param_index("k1"))];
      if (c.max_static_deflection_m) add(m1 * c.gravity_m_per_s2 / k1 / *c.max_static_deflection_m - 1.0);
      if (c.min_body_frequency_hz) {
        const double f = std::sqrt(std::max(k1, 0.0) / m1) / (2.0 * M_PI);
        add(1.0 - f / *c.min_body_frequency_hz);
      }
    }
    if (c.max_working_space_m) add(3.0 * s.rms[1] / *c.max_working_space_m - 1.0);
    s.constraint_penalty = pen;
  }
  s.J = s.parts.J + s.constraint_penalty;
  if (!std::isfinite(s.J)) {  // defensive: never hand a NaN to the GA
    s.status = sim::Status::Diverged;
    s.message = "objective is not finite";
    s.J = infeasible_score(s.status);
  }
  return s;
}

Score Scorer::score(const std::vector<double>& x) const {
  if (x.size() != problem_.variables.size()) {
    Score s;
    s.status = sim::Status::Inadmissible;
    s.message = "expected " + std::to_string(problem_.variables.size()) + " design variables";
    s.J = infeasible_score(s.status);
    return s;
  }
  for (double v : x)
    if (!std::isfinite(v)) {
      Score s;
      s.status = sim::Status::Inadmissible;
      s.message = "design variable is not finite";
      s.J = infeasible_score(s.status);
      return s;
    }
  sim::RmsResult r;
  try {
    r = sim::rms(problem_.model, params(x), problem_.road, problem_.method, problem_.sim, problem_.eql);
  } catch (const std::exception& e) {
    // The analyses report trouble through Status; anything thrown still must not reach pagmo.
    r.status = sim::Status::Inadmissible;
    r.message = e.what();
  }
  return finish(x, r);
}

bool Scorer::has_exact_gradient(std::string* why) const {
  const auto set = [&](const char* w) {
    if (why != nullptr) *why = w;
    return false;
  };
  if (problem_.method != sim::RmsMethod::Covariance)
    return set("only the covariance method has exact derivatives (equivalent linearisation and simulation do not)");
  if (problem_.model->linear_p == nullptr)
    return set("the model does not provide linear_p (the parameter derivatives of its linearisation)");
  return true;
}

Score Scorer::score_gradient(const std::vector<double>& x, std::vector<double>& d_rms) const {
  d_rms.clear();
  if (!has_exact_gradient()) {
    Score s = score(x);
    if (s.feasible()) {
      s.status = sim::Status::Unsupported;
      s.message = "no exact derivatives for this problem";
      s.J = infeasible_score(s.status);
    }
    return s;
  }
  // The same argument checks as score(): an ill-formed x never reaches the analysis.
  bool well_formed = x.size() == problem_.variables.size();
  for (double v : x) well_formed = well_formed && std::isfinite(v);
  if (!well_formed) return score(x);
  std::vector<int> wrt;
  for (const auto& v : problem_.variables) wrt.push_back(v.index);
  sim::RmsGradient g;
  try {
    g = sim::rms_covariance_gradient(problem_.model, params(x), problem_.road, wrt);
  } catch (const std::exception& e) {
    g.value.status = sim::Status::Inadmissible;
    g.value.message = e.what();
  }
  Score s = finish(x, g.value);
  if (!s.feasible()) return s;
  const size_t n = wrt.size();
  d_rms.resize(3 * n);
  for (size_t k = 0; k < 3; ++k)
    for (size_t i = 0; i < n; ++i) d_rms[k * n + i] = g.d_rms[static_cast<size_t>(out_idx_[k]) * n + i];
  return s;
}

std::vector<Score> Scorer::score_all(const std::vector<std::vector<double>>& xs, unsigned threads) const {
  std::vector<Score> out(xs.size());
  if (xs.empty()) return out;
  const bool batched = problem_.method == sim::RmsMethod::Simulation;
  // Fixed chunk size, independent of the thread count: a chunk's result depends only on its members.
  const size_t chunk = batched ? 16 : 1;
  const size_t n_chunks = (xs.size() + chunk - 1) / chunk;

  auto run_chunk = [&](size_t c) {
    const size_t begin = c * chunk, end = std::min(xs.size(), begin + chunk);
    if (!batched) {
      for (size_t i = begin; i < end; ++i) out[i] = score(xs[i]);
      return;
    }
    // Only well-formed candidates go into the batch; the rest are scored (as infeasible) directly.
    std::vector<size_t> idx;
    std::vector<std::vector<double>> ps;
    for (size_t i = begin; i < end; ++i) {
      bool ok = xs[i].size() == problem_.variables.size();
      for (double v : xs[i]) ok = ok && std::isfinite(v);
      if (!ok) {
        out[i] = score(xs[i]);
        continue;
      }
      idx.push_back(i);
      ps.push_back(params(xs[i]));
    }
    if (ps.empty()) return;
    std::vector<sim::RmsResult> rs;
    try {
      rs = sim::rms_simulation_batch(problem_.model, ps, problem_.road, problem_.sim);
    } catch (const std::exception& e) {
      rs.assign(ps.size(), sim::RmsResult{});
      for (auto& r : rs) {
        r.status = sim::Status::Inadmissible;
        r.message = e.what();
      }
    }
    for (size_t j = 0; j < idx.size(); ++j) {
      sim::RmsResult r;
      if (j < rs.size()) {
        r = rs[j];
      } else {
        r.status = sim::Status::Diverged;
        r.message = "missing batch result";
      }
      out[idx[j]] = finish(xs[idx[j]], r);
    }
  };

  unsigned T = threads == 0 ? std::max(1u, std::thread::hardware_concurrency()) : threads;
  T = static_cast<unsigned>(std::min<size_t>(T, n_chunks));
  if (T <= 1) {
    for (size_t c = 0; c < n_chunks; ++c) run_chunk(c);
    return out;
  }
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t c = next.fetch_add(1); c < n_chunks; c = next.fetch_add(1)) run_chunk(c);
  };
  std::vector<std::thread> pool;
  pool.reserve(T - 1);
  for (unsigned t = 1; t < T; ++t) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  return out;
}

bool dominates(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) throw std::invalid_argument("dominates: objective vectors differ in size");
  bool strictly = false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i] > b[i]) return false;
    if (a[i] < b[i]) strictly = true;
  }
  return strictly;
}

std::vector<bool> dominated_by_front(const std::vector<ParetoPoint>& front, const std::vector<std::vector<double>>& ratios) {
  std::vector<bool> out;
  out.reserve(ratios.size());
  for (const auto& r : ratios) {
    bool dom = false;
    for (const auto& f : front) dom = dom || dominates(f.ratios, r);
    out.push_back(dom);
  }
  return out;
}

std::vector<BoundReport> bound_report(const std::vector<DesignVariable>& vars, const std::vector<double>& x) {
  std::vector<BoundReport> out;
  for (size_t i = 0; i < vars.size() && i < x.size(); ++i) {
    BoundReport b{vars[i].name, x[i], vars[i].lo, vars[i].hi, 0.0, ""};
    const double range = b.hi - b.lo;
    b.position = range > 0 ? (b.value - b.lo) / range : 0.0;
    std::ostringstream note;
    note.precision(2);
    note << std::fixed;
    if (b.value <= b.lo) note << b.name << " at its lower bound";
    else if (b.value >= b.hi) note << b.name << " at its upper bound";
    else if (b.position < 0.05) note << b.name << " " << 100.0 * b.position << " % of its range above the lower bound";
    else if (b.position > 0.95) note << b.name << " " << 100.0 * (1.0 - b.position) << " % of its range below the upper bound";
    else note << b.name << " interior (" << 100.0 * b.position << " % of its range)";
    b.note = note.str();
    out.push_back(b);
  }
  return out;
}

}  // namespace isd::optim
