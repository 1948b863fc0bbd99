// Steps 1–2: the shipped networks, and the road and passive design the rest of the run uses —
// calibrated against the paper's own RMS values unless the user skips it (docs/report.md).
#include "run.h"

#include "paper.h"

#include "isd/optim/calibrate.h"

#include <algorithm>
#include <sstream>

namespace isd::report::detail {

void step_load_models(Run& r) {
  r.log("loading the shipped networks passive, parallel_isd, series_isd");
  r.passive = load_model("passive");
  r.layouts.assign(2, Layout{});
  r.layouts[0].key = "parallel";
  r.layouts[0].network = "parallel_isd";
  r.layouts[1].key = "series";
  r.layouts[1].network = "series_isd";
  for (auto& L : r.layouts) L.lm = load_model(L.network);
  r.summary["models"] = {
      {"passive", r.passive.source}, {"parallel_isd", r.layouts[0].lm.source}, {"series_isd", r.layouts[1].lm.source}};
}

namespace {

/// Identify passive k1, c, the intensity scale and f0 from the paper's 15 RMS values; sets the
/// run's passive design and road and returns summary.json's "calibration" entry.
json calibrate_from_paper(Run& r, Table& cal_table) {
  const ReproduceOptions& o = r.o;
  r.log("calibrating passive k1, c, intensity scale s and f0 against the paper's 15 published RMS values");
  const auto cases = optim::paper_calibration_cases(r.passive.model, r.layouts[0].lm.model, r.layouts[1].lm.model);
  optim::CalibrationOptions co;
  co.population = r.z.cal_population;
  co.generations = r.z.cal_generations;
  co.seed = r.seed;
  co.threads = r.threads;
  co.max_solver_time_s = r.z.cal_seconds;
  const optim::CalibrationResult cr = optim::calibrate(cases, r.road, co);
  const double k1 = cr.estimates.at("passive_k1"), c = cr.estimates.at("passive_c");
  r.p_passive = with_params(r.passive.model, {{"k1", k1}, {"c", c}});
  r.road.intensity_scale = o.intensity_scale.value_or(cr.estimates.at("intensity_scale"));
  r.road.f0_hz = o.f0_hz.value_or(cr.estimates.at("f0"));
  for (const auto& [name, v] : cr.estimates) {
    const auto it = cr.relative_standard_errors.find(name);
    cal_table.rows.push_back({name, fmt(v, 6), it == cr.relative_standard_errors.end() ? "" : fmt(it->second, 3),
                              name == "intensity_scale" && o.intensity_scale ? "overridden by the user"
                              : name == "f0" && o.f0_hz                      ? "overridden by the user"
                                                                             : "estimate"});
  }
  cal_table.rows.push_back({"max_relative_residual", fmt(cr.max_relative_residual, 4), "", "max |model/paper − 1|"});
  cal_table.rows.push_back({"rms_relative_residual", fmt(cr.rms_relative_residual, 4), "", ""});
  cal_table.note =
      "Residuals model/paper − 1 over the paper's passive RMS and its four Table 3 designs (Tables 4, 5), "
      "minimised globally (pagmo2) then by Ceres; " +
      std::to_string(cr.evaluations) + " model evaluations; " +
      (cr.termination.rfind("CONVERGENCE", 0) == 0
           ? std::string("the least-squares solve converged.")
           : "the least-squares solve stopped before converging (Ceres: " + cr.termination + ").");
  Table resid{"calibration_residuals",
              "Calibration residuals at the estimate",
              {"quantity", "paper", "model", "relative_residual_pct", "printed_precision_pct"},
              {},
              ""};
  for (const auto& res : cr.residuals)
    resid.rows.push_back({res.quantity, fmt(res.paper, 5), fmt(res.model, 5), pct(100 * res.relative),
                          fmt(100 * res.precision_relative, 2)});
  r.tables.push_back(cal_table);
  r.tables.push_back(resid);
  json cal_json;
  cal_json["estimates"] = cr.estimates;
  cal_json["relative_standard_errors"] = cr.relative_standard_errors;
  cal_json["max_relative_residual"] = cr.max_relative_residual;
  cal_json["notes"] = cr.notes;
  cal_json["evaluations"] = cr.evaluations;
  cal_json["settings"] = {{"population", co.population},
                          {"generations", co.generations},
                          {"seed", co.seed},
                          {"max_solver_time_s", co.max_solver_time_s}};
  std::ostringstream f;
  f << "Calibration: the paper's 15 published RMS values are matched with passive k1 = " << fmt(k1, 5)
    << " N/m, c = " << fmt(c, 5) << " N·s/m, intensity scale s = " << fmt(cr.estimates.at("intensity_scale"), 4)
    << " and f0 = " << fmt(cr.estimates.at("f0"), 3) << " Hz; the largest relative residual is "
    << pct(100 * cr.max_relative_residual) << " %.";
  r.findings.push_back(html_escape(f.str()));
  for (const auto& n : cr.notes) r.findings.push_back(html_escape("Calibration note: " + n));
  return cal_json;
}

/// The ISO 8608 factor-2 question, computed. ISO 8608 defines the spatial one-sided PSD
/// Gd(n) = G0 (n/n0)^−2; the filter's spatial PSD is G(f = n v)·v. Their ratio, far above the
/// cut-off (n ≫ f0/v), is the convention factor; at n0 itself the cut-off also matters.
void iso8608_findings(Run& r) {
  const sim::RoadSpec& road = r.road;
  sim::RoadSpec unit = road;
  unit.intensity_scale = 1.0;
  const double v = road.speed_m_per_s;
  const double f_hi = 1000.0 * std::max(road.f0_hz, road.n0_per_m * v);
  const double n_hi = f_hi / v;
  const double iso_hi = road.g0() * std::pow(n_hi / road.n0_per_m, -2.0);
  const double factor = unit.displacement_psd_one_sided(f_hi) * v / iso_hi;
  const double ratio_run_n0 = road.displacement_psd_one_sided(road.n0_per_m * v) * v / road.g0();
  r.summary["iso8608"] = {{"contract_over_iso_psd_far_above_cutoff_s1", factor},
                          {"iso_equivalent_intensity_scale", 1.0 / factor},
                          {"run_psd_over_g0_at_n0", ratio_run_n0}};
  std::ostringstream s;
  s << "Road intensity (ISO 8608 factor 2): far above the cut-off isd's δ-correlated road input w (docs/road.md) with "
       "s = 1 gives a "
       "spatial PSD "
    << fmt(factor, 4) << " × ISO 8608's Gd(n) = G0 (n/n0)^−2, so s = " << fmt(1.0 / factor, 4)
    << " is ISO 8608's road. The calibrated s = " << fmt(road.intensity_scale, 4) << " is "
    << (std::fabs(road.intensity_scale - 1.0 / factor) < std::fabs(road.intensity_scale - 1.0)
            ? "closer to ISO 8608's convention than to isd's road formula as written (s = 1)"
            : "closer to isd's road formula as written (s = 1) than to ISO 8608's convention")
    << "; with the run's f0 = " << fmt(road.f0_hz, 3) << " Hz the PSD at n0 is " << fmt(ratio_run_n0, 4)
    << " × G0 (Fig. 2, right).";
  r.findings.push_back(html_escape(s.str()));
  if (!r.o.skip_calibration && !r.o.f0_hz) {
    std::ostringstream f;
    f << "Cut-off frequency: Table 1 prints f0 = 0.01 Hz, but the paper's RMS tables are matched with f0 = "
      << fmt(road.f0_hz, 3) << " Hz (" << fmt(road.f0_hz / 0.01, 3)
      << " × the printed value); the road that produced the paper's numbers was not the one Table 1 describes, "
         "or the tables were computed with other parameters than printed.";
    r.findings.push_back(html_escape(f.str()));
  }
}

}  // namespace

void step_calibration(Run& r) {
  const ReproduceOptions& o = r.o;
  r.road = sim::RoadSpec{};
  if (o.road_class) r.road.road_class = *o.road_class;
  if (o.speed_m_per_s) r.road.speed_m_per_s = *o.speed_m_per_s;
  if (o.g0_m3) r.road.g0_m3 = *o.g0_m3;
  r.road.validate();

  r.p_passive = r.passive.model.defaults();
  Table cal_table{"calibration",
                  "Calibration: what the paper leaves unstated, identified from its own RMS tables",
                  {"quantity", "value", "relative_standard_error", "note"},
                  {},
                  ""};
  json cal_json;
  if (!o.skip_calibration) {
    cal_json = calibrate_from_paper(r, cal_table);
  } else {
    r.road.intensity_scale = o.intensity_scale.value_or(1.0);
    r.road.f0_hz = o.f0_hz.value_or(0.01);
    cal_table.rows.push_back({"skipped", "", "", "isd's defaults s = 1, f0 = 0.01 Hz; passive k1, c as shipped"});
    r.tables.push_back(cal_table);
  }
  r.road.validate();
  const sim::RoadSpec& road = r.road;
  r.summary["calibration"] = cal_json;
  r.summary["road"] = {{"class", std::string(1, road.road_class)},
                       {"speed_m_per_s", road.speed_m_per_s},
                       {"g0_m3", road.g0()},
                       {"n0_per_m", road.n0_per_m},
                       {"f0_hz", road.f0_hz},
                       {"intensity_scale", road.intensity_scale},
                       {"model", "q' = -2 pi f0 q + 2 pi n0 sqrt(s G0 v) w, E[w(t)w(t+tau)] = delta(tau)"}};
  iso8608_findings(r);
}

}  // namespace isd::report::detail
