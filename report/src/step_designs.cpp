// Step 4: per layout, the paper's Table 3 designs under our models, our own optimisation of each
// spring (the paper's GA, then Ceres from several starts) and the NSGA-II front of the linear
// layout. The optimisers run in this fixed order with seeds seed + 100 + k (GA) and seed + 200 + k
// (NSGA-II), k counting every optimisation of the run, so one seed gives one report.
#include "run.h"

#include "paper.h"

namespace isd::report::detail {

namespace {

void paper_designs(Run& r, Layout& L) {
  const Model& m = L.lm.model;
  for (const auto& d : paper::kDesigns) {
    if (d.layout != L.key) continue;
    const bool nl = d.spring == "nonlinear";
    DesignResult& res = nl ? L.paper_nl : L.paper_lin;
    res.label = "paper, " + d.spring;
    res.p = with_params(m, {{"k1", d.k1}, {"b", d.b}, {"c", d.c}, {"eps", d.eps}, {"k3", d.k3}});
    res.cov = evaluate(m, res.p, r.road, sim::RmsMethod::Covariance, r.eval_so, res.label + " " + L.key);
    if (nl)
      evaluate_simulated(r, m, res, res.label + " " + L.key);
    else
      evaluate_exact(r, res);
  }
}

/// Our design of one spring: the paper's GA, then Ceres from every start, the lowest J kept.
void optimise_design(Run& r, Layout& L, bool nl, unsigned ga_seed) {
  const Model& m = L.lm.model;
  DesignResult& d = nl ? L.ours_nl : L.ours_lin;
  d.label = nl ? "ours, nonlinear" : "ours, linear";
  // Linear designs: covariance is exact. Nonlinear designs: equivalent linearisation — the cubic
  // term is ~1e-7 of the linear one (measured in step_time_histories), so it agrees with
  // simulation to far below the simulation's own noise, at a thousandth of the cost.
  const optim::DesignProblem prob =
      design_problem(r, m, nl, nl ? sim::RmsMethod::EquivalentLinearization : sim::RmsMethod::Covariance);
  optim::GaOptions go;
  go.population = r.z.ga_population;
  go.generations = r.z.ga_generations;
  go.crossover_probability = paper::kGaCrossover;
  go.mutation_probability = paper::kGaMutation;
  go.seed = ga_seed;
  go.threads = r.threads;
  r.log("paper GA (pop " + std::to_string(go.population) + ", " + std::to_string(go.generations) + " gens, seed " +
        std::to_string(go.seed) + ") for the " + (nl ? "nonlinear " : "linear ") + L.key + " ISD, method " +
        sim::to_string(prob.method));
  optim::OptimizeResult res = optim::optimize_paper_ga(prob, go);
  d.J_ga = res.J;
  d.evaluations = res.evaluations;
  optim::RefineOptions ro;
  ro.max_solver_time_s = r.z.refine_seconds;
  // Several Ceres starts: the GA's best, the paper's own design of this layout and spring, and
  // (linear designs) our nonlinear optimum's k1, b, c. J has corners at the bounds and the
  // penalty's cliff, so one local start can stall on the wrong side of the cliff; the lowest J is
  // kept (each start's result is in summary.json).
  const optim::Scorer scorer(prob);
  auto start_at = [&](const std::vector<double>& p_full) {
    optim::OptimizeResult st = res;
    st.best_x.clear();
    for (const auto& v : prob.variables) st.best_x.push_back(p_full[static_cast<size_t>(v.index)]);
    const optim::Score sc = scorer.score(st.best_x);
    st.best_params = scorer.params(st.best_x);
    st.J = sc.J;
    st.rms = sc.rms;
    st.bounds = optim::bound_report(prob.variables, st.best_x);
    return st;
  };
  std::vector<std::pair<std::string, optim::OptimizeResult>> starts{{"the GA's best", res}};
  starts.emplace_back("the paper's design", start_at((nl ? L.paper_nl : L.paper_lin).p));
  if (!nl) starts.emplace_back("our nonlinear optimum's k1, b, c", start_at(L.ours_nl.p));
  size_t best = 0;
  std::vector<std::string> terms;
  for (size_t i = 0; i < starts.size(); ++i) {
    const optim::RefineReport rep = optim::refine(prob, starts[i].second, ro);
    terms.push_back(rep.termination);
    d.refine_starts.emplace_back(starts[i].first, starts[i].second.J);
    if (starts[i].second.J < starts[best].second.J) best = i;
  }
  d.J_refine_from_ga = starts[0].second.J;
  d.J_refine_from_paper = starts[1].second.J;
  res = starts[best].second;
  d.J_refined = res.J;
  d.refine_note = "kept the start from " + starts[best].first + "; " + terms[best];
  d.bounds = res.bounds;
  d.p = res.best_params;
  d.cov = evaluate(m, d.p, r.road, sim::RmsMethod::Covariance, r.eval_so, d.label + " " + L.key);
  if (nl)
    evaluate_simulated(r, m, d, d.label + " " + L.key);
  else
    evaluate_exact(r, d);
  r.log("  J after GA " + fmt(d.J_ga, 6) + ", after Ceres " + fmt(d.J_refined, 6) + " (" + d.refine_note + ")");
}

/// NSGA-II front of the linear layout and which of the four designs it dominates.
void pareto_front(Run& r, Layout& L, unsigned nsga_seed) {
  r.log("NSGA-II Pareto front of the linear " + L.key + " ISD (k1, b, c; covariance)");
  const optim::DesignProblem prob = design_problem(r, L.lm.model, false, sim::RmsMethod::Covariance);
  optim::Nsga2Options no;
  no.population = r.z.nsga_population;
  no.generations = r.z.nsga_generations;
  no.seed = nsga_seed;
  no.threads = r.threads;
  const optim::OptimizeResult res = optim::optimize_nsga2(prob, no);
  L.front = res.pareto;
  L.front_dropped = res.pareto_dropped;
  L.nsga_population = res.final_population;
  L.nsga_refused = res.infeasible_reasons;
  L.nsga_evaluations = static_cast<unsigned>(res.evaluations);
  std::vector<std::vector<double>> pts;
  // The front holds ratios to the passive RMS: compare like with like.
  for (const DesignResult* d : {&L.paper_lin, &L.paper_nl, &L.ours_lin, &L.ours_nl}) {
    std::vector<double> v = d->cov.rms;
    for (size_t k = 0; k < v.size() && k < r.rms_pass.size(); ++k) v[k] /= r.rms_pass[k];
    pts.push_back(v);
  }
  // Only feasible members can dominate: a design worse than passive somewhere is no alternative.
  std::vector<optim::ParetoPoint> feasible;
  for (const auto& p : L.front)
    if (p.feasible) feasible.push_back(p);
  L.dominated = optim::dominated_by_front(feasible, pts);
}

}  // namespace

void step_designs(Run& r) {
  unsigned seed_k = 0;
  for (auto& L : r.layouts) {
    paper_designs(r, L);
    // Nonlinear first, so that its optimum can seed the linear refinement.
    for (int nl = 1; nl >= 0; --nl) optimise_design(r, L, nl != 0, r.seed + 100 + seed_k++);
    pareto_front(r, L, r.seed + 200 + seed_k++);
  }
}

}  // namespace isd::report::detail
