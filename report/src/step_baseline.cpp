// Step 3: the passive baseline under the run's road — the denominator of every J and decrease.
#include "run.h"

#include "paper.h"

namespace isd::report::detail {

void step_baseline(Run& r) {
  r.log("passive baseline (covariance, and simulation for its confidence interval)");
  r.eval_so = sim::SimOptions{};
  r.eval_so.duration_s = r.z.eval_duration_s;
  r.eval_so.dt_s = r.z.dt_s;
  r.eval_so.seed = r.o.seed;
  const Model& pm = r.passive.model;
  const Eval pass_cov = evaluate(pm, r.p_passive, r.road, sim::RmsMethod::Covariance, r.eval_so, "passive");
  // The passive simulation is kept batch by batch: every simulated design's J divides by it on
  // the same road realisation (common random numbers), so the draw's own fluctuation cancels.
  Eval pass_sim;
  r.pass_batch_ss = batch_sums_of_squares(pm, r.p_passive, r.road, r.eval_so, "passive", &pass_sim);
  r.rms_pass = pass_cov.rms;
  const std::vector<double>& rms_pass = r.rms_pass;
  Table t{"passive",
          "Passive baseline: RMS under the run's road",
          {"output", "unit", "paper", "ours_covariance", "diff_pct", "ours_simulation", "ci95"},
          {},
          ""};
  for (int k = 0; k < 3; ++k)
    t.rows.push_back({paper::kOutputs[k], paper::kUnits[k], fmt(paper::kPassiveRms[k]), fmt(rms_pass[k]),
                      pct(rel_diff_pct(rms_pass[k], paper::kPassiveRms[k])), fmt(pass_sim.rms[k]),
                      fmt(pass_sim.ci95[k], 2)});
  t.note = "Passive k1 = " + fmt(param(pm, r.p_passive, "k1")) + " N/m, c = " + fmt(param(pm, r.p_passive, "c")) +
           " N·s/m. Covariance: exact stationary RMS (Lyapunov). "
           "Simulation: RK4, dt = " +
           fmt(r.eval_so.dt_s, 2) + " s, " + fmt(r.eval_so.duration_s, 3) + " s after a 5 s transient, seed " +
           std::to_string(r.o.seed) + ", 95 % half-width by batch means.";
  r.tables.push_back(t);
  r.summary["passive"] = {{"params", {{"k1", param(pm, r.p_passive, "k1")}, {"c", param(pm, r.p_passive, "c")}}},
                          {"rms_covariance", rms_pass},
                          {"rms_simulation", pass_sim.rms},
                          {"ci95", pass_sim.ci95}};
}

}  // namespace isd::report::detail
