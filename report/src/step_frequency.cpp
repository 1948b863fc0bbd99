// Step 7: frequency responses per unit road amplitude (Figs. 9–11) and their resonance peaks
// beside the frequencies the paper lists (Section 4.3).
#include "run.h"

#include "paper.h"

#include "isd/sim/freq.h"

#include <algorithm>

namespace isd::report::detail {

namespace {

struct Curves {
  sim::FreqResult pass, lin, nl, nl_hb, paper_nl;
};

struct FreqGrid {
  std::vector<double> fr, fr_hb;  ///< linear method, harmonic balance
  sim::FreqOptions fo;
};

Curves layout_curves(const Run& r, const Layout& L, const FreqGrid& g) {
  const Model& m = L.lm.model;
  Curves c;
  c.pass = sim::freq_response(r.passive.model, r.p_passive, g.fr, sim::FreqMethod::Linear, g.fo);
  c.lin = sim::freq_response(m, L.ours_lin.p, g.fr, sim::FreqMethod::Linear, g.fo);
  c.nl = sim::freq_response(m, L.ours_nl.p, g.fr, sim::FreqMethod::Linear, g.fo);
  c.nl_hb = sim::freq_response(m, L.ours_nl.p, g.fr_hb, sim::FreqMethod::HarmonicBalance, g.fo);
  c.paper_nl = sim::freq_response(m, L.paper_nl.p, g.fr, sim::FreqMethod::Linear, g.fo);
  for (const sim::FreqResult* fr : {&c.pass, &c.lin, &c.nl, &c.nl_hb, &c.paper_nl})
    if (!fr->ok()) throw ReproduceError("frequency response of the " + L.key + " designs: " + fr->message);
  return c;
}

/// One layout's panel of the figure of output k: its data blocks go into f, its peaks into `peaks`.
void layout_panel(const Run& r, size_t li, int k, const Curves& c, const FreqGrid& g, Figure& f, Table& peaks) {
  const auto& L = r.layouts[li];
  const auto pidx = output_indices(r.passive.model);
  const auto idx = output_indices(L.lm.model);
  const int b0 = static_cast<int>(f.blocks.size());
  std::vector<std::vector<double>> main, hb, pk;
  for (size_t i = 0; i < g.fr.size(); ++i)
    main.push_back({g.fr[i], c.pass.magnitude[pidx[k]][i], c.lin.magnitude[idx[k]][i], c.nl.magnitude[idx[k]][i],
                    c.paper_nl.magnitude[idx[k]][i]});
  for (size_t i = 0; i < g.fr_hb.size(); ++i) hb.push_back({g.fr_hb[i], c.nl_hb.magnitude[idx[k]][i]});
  const auto& pp = L.key == "parallel" ? paper::kPeaks[0] : paper::kPeaks[1];
  auto add_peaks = [&](const std::string& design, const char* method, const sim::FreqResult& fr, int oi, bool mark) {
    const auto found = sim::find_peaks(fr.frequency_hz, fr.magnitude[static_cast<size_t>(oi)]);
    for (const auto& p : found) {
      std::string paper_f;
      if (design == "paper, nonlinear")
        paper_f =
            fmt(std::fabs(p.frequency_hz - pp.f_hz[k][0]) < std::fabs(p.frequency_hz - pp.f_hz[k][1]) ? pp.f_hz[k][0]
                                                                                                      : pp.f_hz[k][1],
                4);
      peaks.rows.push_back(
          {L.key, design, method, paper::kOutputs[k], fmt(p.frequency_hz, 4), fmt(p.magnitude, 4), paper_f});
      if (mark) pk.push_back({p.frequency_hz, p.magnitude});
    }
  };
  add_peaks("passive", "linear", c.pass, pidx[k], true);
  add_peaks("ours, linear", "linear", c.lin, idx[k], true);
  add_peaks("ours, nonlinear", "linear", c.nl, idx[k], true);
  add_peaks("ours, nonlinear", "harmonic-balance", c.nl_hb, idx[k], false);
  add_peaks("paper, nonlinear", "linear", c.paper_nl, idx[k], false);
  f.blocks.push_back(main);
  f.blocks.push_back(hb);
  f.blocks.push_back(pk);
  Panel p;
  p.title = std::string("(") + (li == 0 ? "a" : "b") + ") " + L.key + " ISD";
  p.xlabel = "frequency f (Hz)";
  p.ylabel = k == 0 ? "|BA/q| (1/s^2)" : k == 1 ? "|SWS/q| (-)" : "|DTL/q| (N/m)";
  p.logx = true;
  p.logy = true;
  p.extra.push_back("set xrange [0.1:30]");
  p.extra.push_back("set key below maxrows 3 box");
  p.extra.push_back("set bmargin 10");
  p.series = {{b0, "1:2", "passive", kPassiveStyle},
              {b0, "1:3", "linear ISD (ours)", kLinearStyle},
              {b0, "1:4", "nonlinear ISD (ours)", kNonlinStyle},
              {b0, "1:5", "nonlinear ISD (paper)", kPaperStyle},
              {b0 + 1, "1:2", "nonlinear ISD (ours), harmonic balance", kHbStyle},
              {b0 + 2, "1:2", "peaks", "points pt 9 ps 1.3 lc rgb 'black'"}};
  f.panels.push_back(p);
}

}  // namespace

void step_frequency(Run& r) {
  r.log("frequency responses (linear and harmonic balance) and resonance peaks");
  Table peaks{"resonance_peaks",
              "Resonance peaks of the frequency responses",
              {"layout", "design", "method", "output", "peak_hz", "magnitude", "paper_peak_hz"},
              {},
              ""};
  FreqGrid g;
  g.fr = sim::log_space(0.1, 30.0, r.z.freq_points);
  g.fr_hb = sim::log_space(0.1, 30.0, std::max(10, r.z.freq_points / 8));
  g.fo.amplitude_m = 0.01;
  std::vector<Curves> cs;
  for (const auto& L : r.layouts) cs.push_back(layout_curves(r, L, g));
  for (int k = 0; k < 3; ++k) {
    Figure f;
    f.name = std::string(9 + k < 10 ? "fig0" : "fig") + std::to_string(9 + k) + "_" + paper::kOutputs[k] + "_freq";
    f.height = 640;
    f.caption = std::string("Fig. ") + std::to_string(9 + k) + ": frequency response of " + paper::kLongNames[k] +
                " per unit road amplitude, (a) parallel, (b) series ISD; linear method for every design, harmonic "
                "balance (road amplitude " +
                fmt(g.fo.amplitude_m, 2) + " m) for our nonlinear design; ▲ resonance peaks.";
    f.width = 1200;
    for (size_t li = 0; li < r.layouts.size(); ++li) layout_panel(r, li, k, cs[li], g, f, peaks);
    r.figs.push_back(f);
  }
  peaks.note = "Local maxima of the sampled magnitude (" + std::to_string(r.z.freq_points) +
               " log-spaced points 0.1–30 Hz) refined by a parabola. The CSV's paper_peak_hz column is the nearer of "
               "the two frequencies the paper lists for its nonlinear design (Section 4.3).";
  r.tables.push_back(peaks);
}

}  // namespace isd::report::detail
