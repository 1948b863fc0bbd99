// A scored design as a result (fill_result_from_score), Pareto dominance, and where a design sits
// in its bounds: what the optimisers report about the designs the Scorer scored (score.cpp).
#include "isd/optim/optimize.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace isd::optim {

void fill_result_from_score(OptimizeResult& res, const Scorer& scorer, const std::vector<double>& x, const Score& s) {
  const DesignProblem& P = scorer.problem();
  res.method = sim::to_string(P.method);
  res.outputs = P.outputs;
  res.passive_rms = scorer.baseline_rms();
  res.passive_rms.resize(res.outputs.size(), NAN);
  res.best_x = x;
  res.best.clear();
  for (size_t i = 0; i < P.variables.size(); ++i) res.best[P.variables[i].name] = x[i];
  res.best_params = scorer.params(x);
  res.J = s.J;
  res.objective = s.parts;
  res.objective_names.clear();
  for (const auto& o : scorer.objectives()) res.objective_names.push_back(o.name);
  res.objectives = s.objectives;
  res.constraint_texts.clear();
  for (const auto& c : scorer.constraints()) res.constraint_texts.push_back(c.text);
  res.constraint_value = s.constraint_value;
  res.constraint_bound = s.constraint_bound;
  res.constraint_satisfied = s.satisfied;
  res.feasible = s.feasible() && s.constraints_satisfied;
  res.rms = s.rms;
  res.ci95 = s.ci95;
  res.decrease_percent.clear();
  for (size_t k = 0; k < s.rms.size(); ++k)
    res.decrease_percent.push_back(100.0 * (1.0 - s.rms[k] / res.passive_rms[k]));
  res.bounds = bound_report(P.variables, x);
  if (const TimeDomainPlan* plan = scorer.time_domain_plan()) {
    res.time_domain_duration_s = plan->duration_s;
    res.time_domain_dt_s = plan->dt_s;
    res.time_domain_how = plan->how;
  }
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

std::vector<bool> dominated_by_front(const std::vector<ParetoPoint>& front,
                                     const std::vector<std::vector<double>>& ratios) {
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
    if (b.value <= b.lo)
      note << b.name << " at its lower bound";
    else if (b.value >= b.hi)
      note << b.name << " at its upper bound";
    else if (b.position < 0.05)
      note << b.name << " " << 100.0 * b.position << " % of its range above the lower bound";
    else if (b.position > 0.95)
      note << b.name << " " << 100.0 * (1.0 - b.position) << " % of its range below the upper bound";
    else
      note << b.name << " interior (" << 100.0 * b.position << " % of its range)";
    b.note = note.str();
    out.push_back(b);
  }
  return out;
}

}  // namespace isd::optim
