// Scoring a design: the paper's J, infeasibility, engineering constraints, parallel population scoring
// (results.cpp turns a score into a result).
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
    case sim::Status::Diverged:
      return kInfeasibleScore + 1.0;
    case sim::Status::Unstable:
      return kInfeasibleScore + 2.0;
    case sim::Status::Unsupported:
      return kInfeasibleScore + 3.0;
    case sim::Status::Inadmissible:
      return kInfeasibleScore + 4.0;
    case sim::Status::Ok:
      break;
  }
  return kInfeasibleScore + 5.0;
}

std::string num(double v) {
  std::ostringstream o;
  o.precision(12);
  o << v;
  return o.str();
}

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

namespace {

ExprRef output_ref(const Model& model, const std::string& name) {
  const int k = model.output_index(name);
  if (k < 0) throw std::invalid_argument("model '" + model.name() + "' has no output '" + name + "'");
  return {ExprRef::Rms, k, name, {}};
}

}  // namespace

ProblemObjective paper_objective_expr(const Model& model, const std::vector<std::string>& outputs,
                                      const std::vector<int>& base_idx, const Weights& w) {
  if (outputs.size() != 3 || base_idx.size() != 3)
    throw std::invalid_argument("the paper's J needs 3 outputs (BA, SWS, DTL) and their baseline");
  // The same operations in the same order as paper_objective_from_ratios (bit-identical J):
  // w1·(w1·r_BA + w2·r_SWS) + w2·r_DTL with r = rms/baseline.
  ProblemObjective o;
  o.name = "J";
  CompiledExpr& e = o.expr;
  for (size_t k = 0; k < 3; ++k) {
    e.refs.push_back(output_ref(model, outputs[k]));
    e.refs.push_back({ExprRef::Baseline, base_idx[k], outputs[k], {}});
  }
  auto ratio = [&](int k) {
    e.value.code.push_back({ExprOp::Load, 2 * k, 0.0});
    e.value.code.push_back({ExprOp::Load, 2 * k + 1, 0.0});
    e.value.code.push_back({ExprOp::Div, 0, 0.0});
  };
  auto number = [&](double v) { e.value.code.push_back({ExprOp::Number, 0, v}); };
  auto op = [&](ExprOp k) { e.value.code.push_back({k, 2, 0.0}); };
  number(w.w1);
  number(w.w1), ratio(0), op(ExprOp::Mul);
  number(w.w2), ratio(1), op(ExprOp::Mul);
  op(ExprOp::Add);
  op(ExprOp::Mul);
  number(w.w2), ratio(2), op(ExprOp::Mul);
  op(ExprOp::Add);
  auto s = [](double v) { return num(v); };
  e.text = s(w.w1) + "*(" + s(w.w1) + "*rms(" + outputs[0] + ")/baseline(" + outputs[0] + ") + " + s(w.w2) + "*rms(" +
           outputs[1] + ")/baseline(" + outputs[1] + ")) + " + s(w.w2) + "*rms(" + outputs[2] + ")/baseline(" +
           outputs[2] + ")";
  return o;
}

std::vector<ProblemConstraint> paper_constraints(const Model& model, const std::vector<std::string>& outputs,
                                                 const std::vector<int>& base_idx) {
  std::vector<ProblemConstraint> out;
  for (size_t k = 0; k < outputs.size() && k < base_idx.size(); ++k) {
    ProblemConstraint c;
    c.lhs = expr_ref(output_ref(model, outputs[k]));
    c.rhs = expr_ref({ExprRef::Baseline, base_idx[k], outputs[k], {}});
    c.text = "rms(" + outputs[k] + ") <= baseline(" + outputs[k] + ")";
    out.push_back(c);
  }
  return out;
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
  paper_ = P.objectives.empty();
  if (paper_ && P.outputs.size() != 3)
    throw std::invalid_argument("design problem: the paper's J needs exactly 3 scored outputs (BA, SWS, DTL)");
  for (const auto& name : P.outputs) {
    const int k = P.model.output_index(name);
    if (k < 0) throw std::invalid_argument("model '" + P.model.name() + "' has no output '" + name + "'");
    out_idx_.push_back(k);
  }
  if (P.constraints.max_static_deflection_m || P.constraints.min_body_frequency_hz)
    if (P.model.param_index("m1") < 0 || P.model.param_index("k1") < 0)
      throw std::invalid_argument("constraints on static deflection / body frequency need parameters m1 and k1");
  P.road.validate();

  // Baseline: every output of the baseline model (what ExprRef::Baseline indexes), or the given RMS.
  std::vector<int> base_idx;
  if (P.baseline_rms) {
    baseline_values_ = *P.baseline_rms;
    baseline_ = *P.baseline_rms;
    for (size_t k = 0; k < baseline_.size(); ++k) base_idx.push_back(static_cast<int>(k));
  } else if (P.baseline_model.valid()) {
    const auto r =
        sim::rms(P.baseline_model, P.baseline_params.empty() ? P.baseline_model.defaults() : P.baseline_params, P.road,
                 P.method, P.sim, P.eql);
    // Under deterministic inputs alone there is no stationary RMS to compare with: a problem that
    // does not use baseline() (time-domain measures) goes on without one.
    const bool no_rms = P.road.signals && !P.road.signals->any_stochastic() && !paper_;
    if (!r.ok() && !no_rms)
      throw std::runtime_error("baseline '" + P.baseline_model.name() + "' cannot be evaluated: " + r.message);
    if (r.ok()) baseline_values_ = r.rms;
    for (const auto& name : P.outputs) {
      const int k = P.baseline_model.output_index(name);
      if (k < 0 && paper_) throw std::invalid_argument("baseline model has no output '" + name + "'");
      base_idx.push_back(k);
      baseline_.push_back(k >= 0 && r.ok() ? r.rms[static_cast<size_t>(k)] : NAN);
    }
  } else if (paper_) {
    throw std::invalid_argument("design problem: give baseline_rms or a baseline model (e.g. the passive network)");
  }
  if (paper_) {
    if (baseline_.size() != 3) throw std::invalid_argument("baseline RMS needs 3 values (BA, SWS, DTL)");
    for (size_t k = 0; k < 3; ++k)
      if (!finite_positive(baseline_[k]))
        throw std::runtime_error("baseline RMS of " + P.outputs[k] + " is not positive and finite");
    objectives_.push_back(paper_objective_expr(P.model, P.outputs, base_idx, P.weights));
    constraints_ = paper_constraints(P.model, P.outputs, base_idx);
  } else {
    objectives_ = P.objectives;
    constraints_ = P.problem_constraints;
  }
  // The engineering shorthands, in the expression language.
  const Constraints& c = P.constraints;
  const auto param = [&](const char* n) { return expr_ref({ExprRef::Param, P.model.param_index(n), n, {}}); };
  if (c.max_static_deflection_m) {
    ProblemConstraint k;
    k.lhs = expr_mul_pow(expr_linear({c.gravity_m_per_s2}, {param("m1")}, ""), param("k1"), -1.0, "");
    k.rhs = expr_number(*c.max_static_deflection_m);
    k.text = "m1*" + num(c.gravity_m_per_s2) + "/k1 <= " + num(*c.max_static_deflection_m);
    constraints_.push_back(k);
  }
  if (c.min_body_frequency_hz) {
    ProblemConstraint k;
    CompiledExpr ratio = expr_mul_pow(param("k1"), param("m1"), -1.0, "");
    ratio.value.code.push_back({ExprOp::Sqrt, 0, 0.0});
    k.lhs = expr_linear({1.0 / (2.0 * M_PI)}, {ratio}, "");
    k.rhs = expr_number(*c.min_body_frequency_hz);
    k.less_equal = false;
    k.text = "sqrt(k1/m1)/(2*pi) >= " + num(*c.min_body_frequency_hz);
    constraints_.push_back(k);
  }
  if (c.max_working_space_m) {
    const int k_sws = P.model.output_index("SWS");
    if (k_sws < 0) throw std::invalid_argument("--max-working-space needs an output named SWS");
    ProblemConstraint k;
    k.lhs = expr_linear({3.0}, {expr_ref({ExprRef::Rms, k_sws, "SWS", {}})}, "");
    k.rhs = expr_number(*c.max_working_space_m);
    k.text = "3*rms(SWS) <= " + num(*c.max_working_space_m);
    constraints_.push_back(k);
  }
  if (objectives_.empty()) throw std::invalid_argument("design problem: no objective");
  // Every slot must exist: a parameter of the model, an output of the model, a baseline value.
  auto check = [&](const CompiledExpr& e, const std::string& where) {
    try {
      e.validate();
    } catch (const std::invalid_argument& err) {
      throw std::invalid_argument(where + ": " + err.what());
    }
    for (const auto& r : e.refs) {
      const bool of_output = r.kind == ExprRef::Rms || r.kind == ExprRef::Hinf || r.time_domain();
      const int n = r.kind == ExprRef::Param ? P.model.n_params()
                    : of_output              ? P.model.n_outputs()
                                             : static_cast<int>(baseline_values_.size());
      if (r.index < 0 || r.index >= n) {
        if (r.kind == ExprRef::Baseline && baseline_values_.empty())
          throw std::invalid_argument(
              where + " uses baseline(" + r.name +
              ") but the problem has no baseline (give --baseline NET or a 'baseline FILE' line)");
        throw std::invalid_argument(where + ": '" + r.name + "' is not a " +
                                    (r.kind == ExprRef::Param ? "parameter of the model"
                                     : of_output              ? "output of the model"
                                                              : "output of the baseline"));
      }
      if (r.kind == ExprRef::Hinf) {
        const int channels = P.model->n_roads > 0 ? P.model->n_tracks + P.model->n_forces : 1;
        const int ch = r.inputs.empty() ? -1 : r.inputs.front();
        if (r.inputs.size() > 1 || ch >= channels || (ch < 0 && channels > 1))
          throw std::invalid_argument(where + ": hinf(" + r.name + ") needs one input of the model named (it has " +
                                      std::to_string(channels) + ")");
        if (std::find(hinf_channels_.begin(), hinf_channels_.end(), ch) == hinf_channels_.end())
          hinf_channels_.push_back(ch);
      }
      if (r.kind == ExprRef::Baseline && !std::isfinite(baseline_values_[static_cast<size_t>(r.index)]))
        throw std::runtime_error(where + ": baseline(" + r.name + ") is not finite");
    }
  };
  for (const auto& o : objectives_) check(o.expr, "objective '" + o.name + "'");
  for (const auto& k : constraints_) {
    check(k.lhs, "constraint '" + k.text + "'");
    check(k.rhs, "constraint '" + k.text + "'");
  }
  // rms(OUT, IN, ...) needs each input's share of the variance, which only the covariance route of
  // a several-input model reports (sim::RmsResult::input_variance).
  const auto mentions_rms = [](const CompiledExpr& e) {
    for (const auto& r : e.refs)
      if (r.kind == ExprRef::Rms) return true;
    return false;
  };
  for (const auto& o : objectives_) uses_rms_ = uses_rms_ || mentions_rms(o.expr);
  for (const auto& k : constraints_) uses_rms_ = uses_rms_ || mentions_rms(k.lhs) || mentions_rms(k.rhs);
  for (const auto& o : objectives_) splits_inputs_ = splits_inputs_ || o.expr.splits_inputs();
  for (const auto& k : constraints_) splits_inputs_ = splits_inputs_ || k.lhs.splits_inputs() || k.rhs.splits_inputs();
  if (splits_inputs_ && P.method != sim::RmsMethod::Covariance)
    throw std::invalid_argument(
        "rms(OUT, IN, ...) names inputs: that needs the covariance method (--method covariance); simulation and "
        "equivalent linearisation give each output's total RMS over all inputs only");
  // peak(), vdv(), mean_square(): one plan for every candidate (time_domain.h).
  bool uses_td = false;
  for (const auto& o : objectives_) uses_td = uses_td || o.expr.uses_time_domain();
  for (const auto& k : constraints_) uses_td = uses_td || k.lhs.uses_time_domain() || k.rhs.uses_time_domain();
  if (uses_td) {
    td_plan_ = std::make_shared<const TimeDomainPlan>(plan_time_domain(P.model, P.base_params, P.road, P.time_domain));
    skip_rms_ = !uses_rms_ && !(P.road.signals && P.road.signals->any_stochastic());
  }
  if (splits_inputs_ && P.model->n_roads <= 0 && !P.road.signals)
    throw std::invalid_argument("rms(OUT, IN, ...) names inputs, but model '" + P.model.name() +
                                "' has one road only (its rms(OUT) is already that input's)");
}

std::vector<double> Scorer::params(const std::vector<double>& x) const {
  std::vector<double> p = problem_.base_params;
  const size_t n = std::min(x.size(), problem_.variables.size());
  for (size_t i = 0; i < n; ++i) p[static_cast<size_t>(problem_.variables[i].index)] = x[i];
  return p;
}

Score Scorer::finish(const std::vector<double>& x, const sim::RmsResult& r,
                     const std::vector<sim::HinfGradient>* hg) const {
  Score s;
  s.status = r.status;
  s.message = r.message;
  s.reason = r.reason;
  const auto bad = [&](const std::string& why) {
    s.status = sim::Status::Diverged;
    s.message = why;
  };
  // The H∞ norms of the hinf() slots: from the gradient run when it gave them, else computed here.
  for (size_t j = 0; j < hinf_channels_.size() && s.feasible(); ++j) {
    sim::HinfResult h;
    if (hg != nullptr) {
      h = (*hg)[j].value;
    } else {
      try {
        h = sim::hinf(problem_.model, params(x), hinf_channels_[j], problem_.road);
      } catch (const std::exception& e) {
        h.status = sim::Status::Inadmissible;
        h.message = e.what();
      }
    }
    if (!h.ok()) {
      s.status = h.status;
      s.message = h.message;
      s.reason = h.reason;
      break;
    }
    s.hinf.emplace_back(hinf_channels_[j], h.value);
    if (hg != nullptr) s.d_hinf.push_back((*hg)[j].d_value);
  }
  // The time-domain slots: one simulation of the deterministic inputs (time_domain.h).
  if (td_plan_ && s.feasible()) {
    TimeDomainMeasures m = time_domain_measures(problem_.model, params(x), problem_.road, *td_plan_);
    if (m.ok()) {
      s.time_domain = {std::move(m.peak), std::move(m.vdv), std::move(m.mean_square)};
    } else {
      s.status = m.status;
      s.message = "time-domain run: " + m.message;
      s.reason = m.reason;
    }
  }
  if (r.ok() && !skip_rms_) {
    for (size_t k = 0; k < out_idx_.size(); ++k) {
      const size_t o = static_cast<size_t>(out_idx_[k]);
      const double v = o < r.rms.size() ? r.rms[o] : NAN;
      // An output with no stationary RMS by its nature (refused with a reason: a random walk, white
      // noise) is no fault of the design: it stays null, and only an objective or constraint that
      // reads it makes the design unscorable (below). Any other non-finite RMS is a failed analysis.
      const bool refused = (o < r.refused.size() && !r.refused[o].empty()) || (std::isinf(v) && v > 0);
      if (!refused && (!std::isfinite(v) || v < 0.0)) {
        bad("RMS of " + problem_.outputs[k] + " is not finite");
        break;
      }
      s.rms.push_back(v);
      if (o < r.ci95.size()) s.ci95.push_back(r.ci95[o]);
    }
  }
  if (s.feasible()) {
    s.all_rms = r.rms;
    s.input_variance = r.input_variance;
    const std::vector<double> p = params(x);
    const auto value = [&](const CompiledExpr& e) {
      return e.eval(e.slots(p, s.all_rms, baseline_values_, s.input_variance, s.hinf, s.time_domain));
    };
    for (const auto& o : objectives_) {
      const double v = value(o.expr);
      if (!std::isfinite(v)) {
        bad("objective '" + o.name + "' is not finite");
        break;
      }
      s.objectives.push_back(v);
    }
    for (size_t k = 0; k < constraints_.size() && s.feasible(); ++k) {
      const ProblemConstraint& c = constraints_[k];
      const double l = value(c.lhs), h = value(c.rhs);
      if (std::isnan(l) || std::isnan(h)) {
        bad("constraint '" + c.text + "' cannot be evaluated");
        break;
      }
      const bool ok = c.less_equal ? l <= h : l >= h;
      s.constraint_value.push_back(l);
      s.constraint_bound.push_back(h);
      s.satisfied.push_back(ok);
      s.constraints_satisfied = s.constraints_satisfied && ok;
    }
  }
  if (!s.feasible()) {
    s.rms.clear();
    s.ci95.clear();
    s.all_rms.clear();
    s.input_variance.clear();
    s.hinf.clear();
    s.d_hinf.clear();
    s.time_domain.clear();
    s.objectives.clear();
    s.constraint_value.clear();
    s.constraint_bound.clear();
    s.satisfied.clear();
    s.constraints_satisfied = false;
    s.J = infeasible_score(s.status);
    return s;
  }
  if (baseline_.size() == s.rms.size())
    for (size_t k = 0; k < s.rms.size(); ++k) s.ratios.push_back(s.rms[k] / baseline_[k]);
  if (s.ratios.size() == 3)
    s.parts = paper_objective_from_ratios(s.ratios[0], s.ratios[1], s.ratios[2], problem_.weights);
  // The paper's rule for every constraint: a flat penalty when any is violated.
  s.constraint_penalty = s.constraints_satisfied ? 0.0 : problem_.weights.penalty;
  s.J = s.objectives[0] + s.constraint_penalty;
  if (paper_) {
    s.parts.J = s.J;
    s.parts.penalty = s.constraint_penalty;
    s.parts.worse_than_passive = !s.constraints_satisfied;
  }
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
    if (skip_rms_)
      r.rms.assign(static_cast<size_t>(problem_.model.n_outputs()), NAN);  // no stochastic input: no RMS to take
    else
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
  if (td_plan_)
    return set(
        "the time-domain measures (peak, vdv, mean_square) have no exact derivatives: central differences, step "
        "relative to each variable (RefineOptions::relative_step)");
  if (splits_inputs_)
    return set("rms(OUT, IN, ...) naming inputs has no exact derivatives yet (the gradient is of the total RMS)");
  if (problem_.method != sim::RmsMethod::Covariance)
    return set("only the covariance method has exact derivatives (equivalent linearisation and simulation do not)");
  if (problem_.model->linear_p == nullptr)
    return set("the model does not provide linear_p (the parameter derivatives of its linearisation)");
  if (problem_.road.signals && uses_rms_)
    return set(
        "the covariance sensitivities of signal inputs (docs/inputs.md) are not implemented (rms() of them "
        "has no exact derivatives; hinf() has)");
  if (problem_.model->n_roads > 0 && uses_rms_ && problem_.road.white_velocity())
    return set("a model with several inputs has no covariance under f0 = 0");
  return true;
}

Score Scorer::score_gradient(const std::vector<double>& x, std::vector<double>& d_rms) const {
  // The rows of the scored outputs out of score_gradient_all's derivatives of every output.
  std::vector<double> d_all;
  Score s = score_gradient_all(x, d_all);
  d_rms.clear();
  if (d_all.empty()) return s;
  const size_t n = problem_.variables.size();
  d_rms.resize(out_idx_.size() * n);
  for (size_t k = 0; k < out_idx_.size(); ++k)
    for (size_t i = 0; i < n; ++i) d_rms[k * n + i] = d_all[static_cast<size_t>(out_idx_[k]) * n + i];
  return s;
}

Score Scorer::score_gradient_all(const std::vector<double>& x, std::vector<double>& d_all) const {
  d_all.clear();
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
    if (problem_.model->n_roads > 0 && !uses_rms_) {
      // No rms() slot needs derivatives (hinf() only): the values, and NaN for their derivatives.
      g.value = sim::rms(problem_.model, params(x), problem_.road, problem_.method, problem_.sim, problem_.eql);
      if (g.value.ok()) g.d_rms.assign(g.value.rms.size() * wrt.size(), NAN);
    } else {
      // Several inputs included (forces, delayed roads, tracks): the adjoint derivatives of
      // sim/src/inputs_gradient.cpp.
      g = sim::rms_covariance_gradient(problem_.model, params(x), problem_.road, wrt);
    }
  } catch (const std::exception& e) {
    g.value.status = sim::Status::Inadmissible;
    g.value.message = e.what();
  }
  // hinf() slots: Danskin's derivative at each norm's peak (sim::hinf_gradient).
  std::vector<sim::HinfGradient> hg;
  for (int c : hinf_channels_) {
    sim::HinfGradient h;
    try {
      // The refinement steps in variables scaled to [0, 1]: the metric of its steps is (hi − lo)².
      sim::HinfOptions ho;
      for (const auto& v : problem_.variables) ho.metric.push_back((v.hi - v.lo) * (v.hi - v.lo));
      h = sim::hinf_gradient(problem_.model, params(x), c, problem_.road, wrt, ho);
    } catch (const std::exception& e) {
      h.value.status = sim::Status::Inadmissible;
      h.value.message = e.what();
    }
    hg.push_back(std::move(h));
  }
  Score s = finish(x, g.value, &hg);
  if (s.feasible()) d_all = g.d_rms;
  return s;
}

std::vector<double> Scorer::expr_gradient(const CompiledExpr& e, const std::vector<double>& x, const Score& s,
                                          const std::vector<double>& d_all) const {
  const size_t n = problem_.variables.size();
  std::vector<double> out(n, 0.0), g;
  e.eval_gradient(e.slots(params(x), s.all_rms, baseline_values_, s.input_variance, s.hinf, s.time_domain), g);
  for (size_t j = 0; j < e.refs.size() && j < g.size(); ++j) {
    const ExprRef& r = e.refs[j];
    if (r.kind == ExprRef::Baseline || g[j] == 0.0) continue;  // the baseline does not move with x
    if (r.time_domain()) {                                     // no exact derivative (has_exact_gradient() is false)
      for (double& v : out) v = NAN;
      continue;
    }
    const std::vector<double>* d_hinf = nullptr;
    if (r.kind == ExprRef::Hinf) {
      const int channel = r.inputs.empty() ? -1 : r.inputs.front();
      for (size_t h = 0; h < s.hinf.size() && h < s.d_hinf.size(); ++h)
        if (s.hinf[h].first == channel) d_hinf = &s.d_hinf[h];
    }
    for (size_t i = 0; i < n; ++i) {
      if (r.kind == ExprRef::Param) {
        if (problem_.variables[i].index == r.index) out[i] += g[j];
      } else if (r.kind == ExprRef::Hinf) {
        const size_t at = static_cast<size_t>(r.index) * n + i;
        out[i] += g[j] * (d_hinf != nullptr && at < d_hinf->size() ? (*d_hinf)[at] : NAN);
      } else {
        const size_t at = static_cast<size_t>(r.index) * n + i;
        out[i] += g[j] * (at < d_all.size() ? d_all[at] : NAN);
      }
    }
  }
  return out;
}

std::vector<Score> Scorer::score_all(const std::vector<std::vector<double>>& xs, unsigned threads) const {
  std::vector<Score> out(xs.size());
  if (xs.empty()) return out;
  const bool batched = problem_.method == sim::RmsMethod::Simulation && !skip_rms_;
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

}  // namespace isd::optim
