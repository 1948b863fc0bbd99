// Step 10: the findings that compare designs — linear vs nonlinear, convergence of the paper's
// GA budget, active bounds, the paper's designs under our models, its resonance peaks — and the
// designs into summary.json. Every sentence is formatted from numbers computed in this run.
#include "run.h"

#include "paper.h"

#include <sstream>

namespace isd::report::detail {

namespace {

std::string linear_vs_nonlinear(const Layout& L) {
  std::ostringstream s;
  const double dJ = L.ours_nl.J_refined - L.ours_lin.J_refined;
  const bool infeasible = L.ours_nl.J_refined >= 100 || L.ours_lin.J_refined >= 100;
  s << "Linear vs nonlinear (" << L.key
    << "): after GA and Ceres our best linear design has J = " << fmt(L.ours_lin.J_refined, 7)
    << " (covariance) and our best nonlinear design J = " << fmt(L.ours_nl.J_refined, 7)
    << " (equivalent linearisation), a difference of " << fmt(dJ, 3) << "; "
    << (infeasible ? "one optimum still carries the penalty, so this comparison is not meaningful."
        : std::fabs(dJ) < 1e-3 * L.ours_lin.J_refined
            ? "less than 0.1 % of J: the nonlinear spring brings no meaningful gain once both optimisations converge."
        : dJ < 0
            ? "the nonlinear optimum is lower by more than 0.1 % — compare the size of its cubic term before crediting "
              "ε."
            : "the linear optimum is lower by more than 0.1 %: the nonlinear optimisation did not converge as far.");
  return s.str();
}

std::string convergence(const Layout& L) {
  std::ostringstream g;
  g << "Convergence (" << L.key << "): the paper's GA budget (" << L.ours_lin.evaluations
    << " evaluations) reached J = " << fmt(L.ours_lin.J_ga, 6) << " (linear) and " << fmt(L.ours_nl.J_ga, 6)
    << " (nonlinear); Ceres from the GA's best reached " << fmt(L.ours_lin.J_refine_from_ga, 6) << " and "
    << fmt(L.ours_nl.J_refine_from_ga, 6) << ", Ceres from the paper's designs "
    << fmt(L.ours_lin.J_refine_from_paper, 6) << " and " << fmt(L.ours_nl.J_refine_from_paper, 6)
    << (L.ours_lin.refine_starts.size() > 2
            ? ", the linear one from our nonlinear optimum's k1, b, c " + fmt(L.ours_lin.refine_starts[2].second, 6)
            : std::string())
    << "; the lowest of each is our design. The paper's own designs score J = " << fmt(L.paper_lin.J, 6)
    << " (linear, exact) and " << fmt(L.paper_nl.J, 6) << " ± " << fmt(L.paper_nl.J_ci95, 2)
    << " (nonlinear, simulated with the passive design on the same road, 95 %) under our models; our nonlinear design "
       "simulated so scores "
    << fmt(L.ours_nl.J, 6) << " ± " << fmt(L.ours_nl.J_ci95, 2) << ".";
  if (L.ours_lin.J_ga >= optim::Weights{}.penalty || L.ours_nl.J_ga >= optim::Weights{}.penalty)
    g << " With the paper's budget the GA's best " << (L.ours_lin.J_ga >= 100 ? "linear " : "")
      << (L.ours_lin.J_ga >= 100 && L.ours_nl.J_ga >= 100 ? "and " : "") << (L.ours_nl.J_ga >= 100 ? "nonlinear " : "")
      << "design still carried the penalty (some RMS worse than passive): 1 200 evaluations did not converge.";
  return g.str();
}

/// "" when no variable of our designs sits on a bound.
std::string active_bounds(const Layout& L) {
  std::ostringstream bd;
  int n_on = 0;
  for (const DesignResult* d : {&L.ours_lin, &L.ours_nl})
    for (const auto& b : d->bounds)
      if (b.position < 1e-3 || b.position > 1 - 1e-3) {
        bd << (n_on++ ? "; " : "") << d->label << " " << b.name << " = " << fmt(b.value, 4) << " ("
           << (b.position < 0.5 ? "lower" : "upper") << " bound " << fmt(b.position < 0.5 ? b.lo : b.hi, 4) << ")";
      }
  if (n_on == 0) return "";
  return "Active bounds (" + L.key + "): " + bd.str() +
         ". The paper's problem has no static-deflection or natural-frequency constraint, so "
         "the optimum is decided by Table 2's box, not by the physics of a usable suspension.";
}

std::string paper_designs_vs_ours(const Layout& L) {
  const auto& pl = L.key == "parallel" ? paper::kDesigns[0] : paper::kDesigns[2];
  const auto& pn = L.key == "parallel" ? paper::kDesigns[1] : paper::kDesigns[3];
  double worst = 0;
  std::string worst_what;
  for (int k = 0; k < 3; ++k) {
    for (int nl = 0; nl < 2; ++nl) {
      const double d = rel_diff_pct(nl ? L.paper_nl.eval.rms[k] : L.paper_lin.eval.rms[k], nl ? pn.rms[k] : pl.rms[k]);
      if (std::fabs(d) > std::fabs(worst)) {
        worst = d;
        worst_what = std::string(nl ? "nonlinear " : "linear ") + paper::kOutputs[k];
      }
    }
  }
  size_t feasible = 0;
  for (const auto& p : L.front) feasible += p.feasible ? 1 : 0;
  std::ostringstream d;
  d << "Paper's designs under our models (" << L.key << "): the largest difference from the paper's printed RMS is "
    << pct(worst) << " % (" << worst_what << "). On the NSGA-II front (" << feasible << " feasible points; "
    << dropped_note(L) << "), the paper's linear design is " << (L.dominated[0] ? "dominated" : "not dominated")
    << ", its nonlinear design " << (L.dominated[1] ? "dominated" : "not dominated") << "; our linear design is "
    << (L.dominated[2] ? "dominated" : "not dominated") << ", our nonlinear design "
    << (L.dominated[3] ? "dominated" : "not dominated") << ".";
  return d.str();
}

/// Paper's peaks vs ours for its nonlinear designs (from the resonance_peaks table).
std::string paper_peaks(const Table& peaks) {
  std::ostringstream s;
  s << "Resonance peaks of the paper's nonlinear designs under our linear frequency response: ";
  bool first = true;
  for (const auto& row : peaks.rows)
    if (row[1] == "paper, nonlinear") {
      s << (first ? "" : "; ") << row[0] << " " << row[3] << " " << row[4] << " Hz (paper " << row[6] << " Hz)";
      first = false;
    }
  s << ".";
  return s.str();
}

}  // namespace

void step_findings(Run& r) {
  for (const auto& L : r.layouts) {
    r.findings.push_back(html_escape(linear_vs_nonlinear(L)));
    r.findings.push_back(html_escape(convergence(L)));
    const std::string bounds = active_bounds(L);
    if (!bounds.empty()) r.findings.push_back(html_escape(bounds));
    r.findings.push_back(html_escape(paper_designs_vs_ours(L)));
  }
  r.findings.push_back(html_escape(paper_peaks(r.table("resonance_peaks"))));

  for (const auto& L : r.layouts) {
    json jl;
    for (const DesignResult* d : {&L.paper_lin, &L.paper_nl, &L.ours_lin, &L.ours_nl})
      jl["designs"].push_back(design_json(L.lm.model, *d));
    size_t feasible = 0;
    for (const auto& p : L.front) feasible += p.feasible ? 1 : 0;
    jl["pareto_points"] = feasible;
    jl["pareto_infeasible_members"] = L.front.size() - feasible;
    jl["pareto_dropped"] = L.front_dropped;
    jl["nsga2_final_population"] = L.nsga_population;
    jl["nsga2_evaluations"] = L.nsga_evaluations;
    jl["dominated_by_front"] = L.dominated;
    r.summary["layouts"][L.key] = jl;
  }
}

}  // namespace isd::report::detail
