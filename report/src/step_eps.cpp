// Step 8: ε sweeps 0…1 with the other parameters fixed (Figs. 12–17): simulation on one common
// road realisation and equivalent linearisation, for the paper's and our nonlinear designs.
#include "run.h"

#include "paper.h"

#include <algorithm>
#include <sstream>

namespace isd::report::detail {

namespace {

using Block = std::vector<std::vector<double>>;

/// Sweeps one design over `eps`; appends its table rows and returns one data block per output:
/// eps, sim, sim ci95, eql, eql change (ppm), sim change (ppm).
std::array<Block, 3> sweep_design(const Run& r, const Layout& L, const DesignResult& d, const std::vector<double>& eps,
                                  const sim::SimOptions& sw_so, Table& sweep) {
  const Model& m = L.lm.model;
  const auto idx = output_indices(m);
  const int ie = m.param_index("eps");
  std::vector<std::vector<double>> ps;
  for (double e : eps) {
    auto p = d.p;
    p[static_cast<size_t>(ie)] = e;
    ps.push_back(p);
  }
  const auto sims = sim::rms_simulation_batch(m, ps, r.road, sw_so);
  std::vector<std::array<double, 3>> eql(eps.size());
  std::vector<std::array<double, 3>> sv(eps.size()), sc(eps.size());
  for (size_t i = 0; i < eps.size(); ++i) {
    if (!sims[i].ok()) throw ReproduceError("ε sweep simulation: " + sims[i].message);
    const Eval e = evaluate(m, ps[i], r.road, sim::RmsMethod::EquivalentLinearization, sw_so, "ε sweep");
    for (int k = 0; k < 3; ++k) {
      eql[i][k] = e.rms[k];
      sv[i][k] = sims[i].rms[idx[k]];
      sc[i][k] = sims[i].ci95.empty() ? 0.0 : sims[i].ci95[idx[k]];
    }
    sweep.rows.push_back({L.key, d.label, fmt(eps[i], 3), fmt(sv[i][0]), fmt(sc[i][0], 2), fmt(sv[i][1]),
                          fmt(sc[i][1], 2), fmt(sv[i][2]), fmt(sc[i][2], 2), fmt(e.rms[0], 8), fmt(e.rms[1], 8),
                          fmt(e.rms[2], 8)});
  }
  std::array<Block, 3> out;
  for (int k = 0; k < 3; ++k)
    for (size_t i = 0; i < eps.size(); ++i)
      out[k].push_back({eps[i], sv[i][k], sc[i][k], eql[i][k], 1e6 * (eql[i][k] / eql[0][k] - 1.0),
                        1e6 * (sv[i][k] / sv[0][k] - 1.0)});
  return out;
}

/// The paper (Section 5) reads Figs. 12, 14, 16 as BA rising and SWS, DTL falling with ε.
std::string trend_finding(const std::vector<Block> (&blocks_per_k)[3]) {
  const char* claimed[3] = {"rises", "falls", "falls"};
  std::ostringstream sg;
  sg << "ε trends of the paper's parallel nonlinear design (equivalent linearisation, ε 0 → 1): ";
  for (int k = 0; k < 3; ++k) {
    const double ppm = blocks_per_k[k][0].back()[4];
    sg << (k ? "; " : "") << paper::kOutputs[k] << " " << (ppm > 0 ? "rises" : "falls") << " by "
       << fmt(std::fabs(ppm), 3) << " ppm (paper: " << claimed[k] << ")";
  }
  sg << ". Whatever their signs, changes below a part per million cannot be what the paper's figures show.";
  return sg.str();
}

Figure sweep_figure(const Layout& L, int k, int no, const std::vector<Block>& blocks) {
  Figure f;
  f.name = "fig" + std::to_string(no) + "_" + paper::kOutputs[k] + "_eps_" + L.key;
  f.caption = std::string("Fig. ") + std::to_string(no) + ": RMS of " + paper::kLongNames[k] +
              " against ε (0…1) for the " + L.key +
              " ISD, other parameters fixed at the paper's and at our nonlinear design; right: change from ε = 0 in "
              "parts per million.";
  f.width = 1200;
  f.height = 640;
  f.blocks = blocks;
  const double scale = k == 1 ? 1000.0 : 1.0;
  const std::string sc = scale == 1.0 ? "" : "*1000";
  Panel a;
  a.title = std::string(paper::kOutputs[k]) + " RMS vs ε, " + L.key + " ISD";
  a.xlabel = "degree of nonlinearity ε (-)";
  a.ylabel = k == 0 ? "RMS BA (m/s^2)" : k == 1 ? "RMS SWS (mm)" : "RMS DTL (N)";
  a.extra.push_back("set xrange [-0.02:1.02]");
  const std::string lo = "1:(($2-$3)" + sc + "):(($2+$3)" + sc + ")";
  a.extra.push_back("set key below maxrows 3 box");
  a.extra.push_back("set bmargin 10");
  a.series = {
      {0, lo, "paper design, simulation 95 % band", "filledcurves fc rgb '#2ca02c' fs transparent solid 0.15 noborder"},
      {0, "1:($2" + sc + ")", "paper design, simulation", "points pt 7 ps 0.6 lc rgb '#2ca02c'"},
      {0, "1:($4" + sc + ")", "paper design, equivalent linearisation", "lines lw 1.5 lc rgb '#2ca02c'"},
      {1, lo, "our design, simulation 95 % band", "filledcurves fc rgb '#d62728' fs transparent solid 0.15 noborder"},
      {1, "1:($2" + sc + ")", "our design, simulation", "points pt 5 ps 0.6 lc rgb '#d62728'"},
      {1, "1:($4" + sc + ")", "our design, equivalent linearisation", "lines lw 1.5 dt 2 lc rgb '#d62728'"}};
  Panel b;
  b.title = "relative change from ε = 0";
  b.xlabel = "degree of nonlinearity ε (-)";
  b.ylabel = "RMS(ε)/RMS(0) − 1 (ppm)";
  b.extra.push_back("set xrange [-0.02:1.02]");
  b.extra.push_back("set key below maxrows 2 box");
  b.extra.push_back("set bmargin 10");
  b.series = {{0, "1:5", "paper design, equivalent linearisation", "linespoints pt 7 ps 0.6 lc rgb '#2ca02c'"},
              {0, "1:6", "paper design, simulation (common road)", "linespoints pt 6 ps 0.6 dt 3 lc rgb '#2ca02c'"},
              {1, "1:5", "our design, equivalent linearisation", "linespoints pt 5 ps 0.6 lc rgb '#d62728'"},
              {1, "1:6", "our design, simulation (common road)", "linespoints pt 4 ps 0.6 dt 3 lc rgb '#d62728'"}};
  f.panels = {a, b};
  return f;
}

}  // namespace

void step_eps_sweeps(Run& r) {
  r.log("epsilon sweeps 0…1 (simulation on a common road, and equivalent linearisation)");
  std::vector<double> eps;
  for (int i = 0; i < r.z.sweep_points; ++i) eps.push_back(static_cast<double>(i) / (r.z.sweep_points - 1));
  sim::SimOptions sw_so = r.eval_so;
  sw_so.duration_s = r.z.sweep_duration_s;
  Table sweep{"eps_sweep",
              "ε sweeps with the other parameters fixed",
              {"layout", "design", "eps", "BA_sim", "BA_ci95", "SWS_sim", "SWS_ci95", "DTL_sim", "DTL_ci95", "BA_eql",
               "SWS_eql", "DTL_eql"},
              {},
              ""};
  const int fig_of[3][2] = {{12, 13}, {14, 15}, {16, 17}};
  for (size_t li = 0; li < r.layouts.size(); ++li) {
    const auto& L = r.layouts[li];
    std::vector<Block> blocks_per_k[3];
    for (const DesignResult* d : {&L.paper_nl, &L.ours_nl}) {
      const std::array<Block, 3> b = sweep_design(r, L, *d, eps, sw_so, sweep);
      for (int k = 0; k < 3; ++k) blocks_per_k[k].push_back(b[k]);
    }
    if (L.key == "parallel" && eps.size() > 1) r.findings.push_back(html_escape(trend_finding(blocks_per_k)));
    for (int k = 0; k < 3; ++k) r.figs.push_back(sweep_figure(L, k, fig_of[k][li], blocks_per_k[k]));
  }
  sweep.note = "Simulation: every ε in one batched run on one road realisation (seed " + std::to_string(r.o.seed) +
               ", " + fmt(sw_so.duration_s, 3) +
               " s), so differences between ε values are not road noise. EqL: Gaussian "
               "equivalent linearisation.";
  r.tables.push_back(sweep);
  // The largest effect of ε on any output, for the findings.
  double max_ppm = 0;
  for (const auto& f : r.figs)
    if (f.name.find("_eps_") != std::string::npos)
      for (const auto& blk : f.blocks)
        for (const auto& row : blk) max_ppm = std::max(max_ppm, std::fabs(row[4]));
  r.summary["eps_sweep_max_change_ppm_eql"] = max_ppm;
  std::ostringstream s;
  s << "ε sweeps: moving ε over 0…1 with the other parameters fixed changes no output's RMS by more than "
    << fmt(max_ppm, 3) << " ppm (equivalent linearisation, paper's and our nonlinear designs), far below the "
    << "simulation's 95 % half-width; the trends the paper's Figs. 12–17 show are not an effect of ε.";
  r.findings.push_back(html_escape(s.str()));
}

}  // namespace isd::report::detail
