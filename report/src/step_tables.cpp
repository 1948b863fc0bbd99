// Step 5: the paper's Tables 3, 4 and 5 — its numbers beside ours and beside its own designs
// evaluated with our models — and our designs' J before and after refinement.
#include "run.h"

#include "paper.h"

#include <map>

namespace isd::report::detail {

namespace {

Table table3(const Run& r) {
  Table t3{"table3_designs",
           "Table 3: optimised parameters — the paper's and ours",
           {"layout", "spring", "parameter", "unit", "paper", "ours", "ours_position_in_range"},
           {},
           ""};
  const std::map<std::string, std::string> units{
      {"k1", "N/m"}, {"b", "kg"}, {"c", "N·s/m"}, {"eps", "-"}, {"k3", "N/m³"}};
  for (const auto& L : r.layouts) {
    const Model& m = L.lm.model;
    for (int nl = 0; nl < 2; ++nl) {
      const DesignResult& pr = nl ? L.paper_nl : L.paper_lin;
      const DesignResult& us = nl ? L.ours_nl : L.ours_lin;
      for (const char* name : {"k1", "b", "c", "eps", "k3"}) {
        if (!nl && (std::string(name) == "eps" || std::string(name) == "k3")) continue;
        std::string pos;
        for (const auto& b : us.bounds)
          if (b.name == name) pos = pct(100 * b.position) + " %";
        t3.rows.push_back({L.key, nl ? "nonlinear" : "linear", name, units.at(name), fmt(param(m, pr.p, name)),
                           fmt(param(m, us.p, name)), pos});
      }
    }
  }
  t3.note =
      "Ours: the paper's GA (population " + std::to_string(r.z.ga_population) + ", " +
      std::to_string(r.z.ga_generations) +
      " generations, crossover 0.8, mutation 0.2; pagmo2 sga, seeded) "
      "then Ceres refinement. Linear designs fix eps = k3 = 0. Position: (value − lo)/(hi − lo) of Table 2's bounds.";
  return t3;
}

/// Table 4 (parallel) or 5 (series).
Table table45(const Run& r, const Layout& L) {
  const std::vector<double>& rms_pass = r.rms_pass;
  Table t{L.key == "parallel" ? "table4_parallel" : "table5_series",
          std::string(L.key == "parallel" ? "Table 4" : "Table 5") + ": RMS of the " + L.key +
              " ISD suspension — the paper's numbers, ours, and the paper's designs under our models",
          {"output", "unit", "passive_paper", "passive_ours", "linear_paper", "linear_ours", "linear_diff_pct",
           "linear_decrease_paper_pct", "linear_decrease_ours_pct", "nonlinear_paper", "nonlinear_ours",
           "nonlinear_ours_ci95", "nonlinear_diff_pct", "nonlinear_decrease_paper_pct", "nonlinear_decrease_ours_pct",
           "paper_linear_design_ours", "paper_nonlinear_design_ours", "paper_nonlinear_design_ci95"},
          {},
          ""};
  const auto& pl = L.key == "parallel" ? paper::kDesigns[0] : paper::kDesigns[2];
  const auto& pn = L.key == "parallel" ? paper::kDesigns[1] : paper::kDesigns[3];
  for (int k = 0; k < 3; ++k) {
    t.rows.push_back({paper::kOutputs[k], paper::kUnits[k], fmt(paper::kPassiveRms[k]), fmt(rms_pass[k]),
                      fmt(pl.rms[k]), fmt(L.ours_lin.eval.rms[k]), pct(rel_diff_pct(L.ours_lin.eval.rms[k], pl.rms[k])),
                      pct(pl.decrease_pct[k]), pct(decrease(L.ours_lin.eval.rms[k], rms_pass[k])), fmt(pn.rms[k]),
                      fmt(L.ours_nl.eval.rms[k]), fmt(L.ours_nl.eval.ci95[k], 2),
                      pct(rel_diff_pct(L.ours_nl.eval.rms[k], pn.rms[k])), pct(pn.decrease_pct[k]),
                      pct(100.0 * (1.0 - L.ours_nl.ratios[k])), fmt(L.paper_lin.eval.rms[k]),
                      fmt(L.paper_nl.eval.rms[k]), fmt(L.paper_nl.eval.ci95[k], 2)});
  }
  const std::vector<double> paper_passive(paper::kPassiveRms.begin(), paper::kPassiveRms.end());
  t.rows.push_back({"J", "-", "1", "1",
                    fmt(optim::paper_objective(std::vector<double>(pl.rms.begin(), pl.rms.end()), paper_passive).J),
                    fmt(L.ours_lin.J), "", "", "",
                    fmt(optim::paper_objective(std::vector<double>(pn.rms.begin(), pn.rms.end()), paper_passive).J),
                    fmt(L.ours_nl.J), fmt(L.ours_nl.J_ci95, 2), "", "", "", fmt(L.paper_lin.J), fmt(L.paper_nl.J),
                    fmt(L.paper_nl.J_ci95, 2)});
  t.note =
      "Decreases are relative to each source's own passive RMS (the CSV adds ours/paper − 1 as the *_diff_pct "
      "columns). Linear designs: exact "
      "covariance; nonlinear designs: simulation (RK4, dt " +
      fmt(r.eval_so.dt_s, 2) + " s, " + fmt(r.eval_so.duration_s, 3) + " s, seed " + std::to_string(r.o.seed) +
      ") with 95 % half-widths. J: the paper's objective against the passive RMS of the same source. For a simulated "
      "design, J and the decreases use the passive design simulated on the same road realisation (same seed, dt "
      "and duration: common random numbers), r = √(Σ SS_design / Σ SS_passive), so the draw's own fluctuation "
      "cancels; J's 95 % half-width (after ±; the CSV's *_ci95 columns) is the delete-one-batch jackknife over " +
      std::to_string(r.eval_so.batches) + " batches. The optimisation's own J is in tables/table3_refinement.csv.";
  return t;
}

/// J of each of our designs before and after the Ceres refinement (by the optimisation's method),
/// and the report's final J of the same design.
Table refinement_table(const Run& r) {
  Table t{"table3_refinement",
          "Our designs: J before and after refinement",
          {"layout", "spring", "optimisation_method", "J_ga", "J_refined", "J_change", "J_refined_from_ga_best",
           "J_refined_from_paper_design", "kept", "J_final", "J_final_ci95", "final_method"},
          {},
          ""};
  for (const auto& L : r.layouts)
    for (const DesignResult* d : {&L.ours_lin, &L.ours_nl}) {
      const bool nl = d == &L.ours_nl;
      t.rows.push_back({L.key, nl ? "nonlinear" : "linear", nl ? "equivalent-linearization" : "covariance",
                        fmt(d->J_ga, 7), fmt(d->J_refined, 7), fmt(d->J_refined - d->J_ga, 3),
                        fmt(d->J_refine_from_ga, 7), fmt(d->J_refine_from_paper, 7), d->refine_note, fmt(d->J, 7),
                        std::isfinite(d->J_ci95) ? fmt(d->J_ci95, 2) : "", d->eval.method});
    }
  t.note =
      "J_ga: the paper's GA alone; J_refined: the lowest J after Ceres from every start (the GA's best, the "
      "paper's design, and for linear designs our nonlinear optimum), by the optimisation's method. J_final: the "
      "same design by the report's final evaluation (linear: exact covariance; nonlinear: simulation on common "
      "random numbers with its 95 % half-width).";
  return t;
}

}  // namespace

void step_tables(Run& r) {
  r.tables.push_back(table3(r));
  r.tables.push_back(refinement_table(r));
  for (const auto& L : r.layouts) r.tables.push_back(table45(r, L));
}

}  // namespace isd::report::detail
