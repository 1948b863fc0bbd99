// `isd report NET`: the analyses of one network, as tables and figures (network_report.h); the
// page itself is assembled in network_page.cpp. Every number shown is computed here, in this run.
#include "network_report_internal.h"

#include "isd/report/reproduce.h"
#include "isd/sim/freq.h"
#include "isd/sim/hinf.h"
#include "isd/sim/inputs.h"
#include "isd/sim/modes.h"
#include "isd/sim/psd.h"
#include "isd/support/files.h"

#include <algorithm>
#include <cmath>

namespace isd::report {
namespace detail {

namespace {

constexpr double kDeg = 57.295779513082320876798154814105;

std::string unit_or(const NetReport& r, size_t o, const std::string& none = "-") {
  return o < r.in.units.size() && !r.in.units[o].empty() ? r.in.units[o] : none;
}
std::string out_name(const NetReport& r, size_t o) { return (*r.in.model)->output_names[o]; }

}  // namespace

void net_model(NetReport& r) {
  const Model& m = *r.in.model;
  Table st{"states", "States", {"#", "state"}, {}, "x_NODE: displacement (m or rad), v_NODE: velocity."};
  for (int i = 0; i < m->n_states; ++i) st.rows.push_back({std::to_string(i + 1), m->state_names[i]});
  r.tables.push_back(st);
  Table pt{"parameters", "Parameters", {"parameter", "value", "bounds"}, {}, "Values after --set."};
  for (int i = 0; i < m.n_params(); ++i) {
    const auto k = static_cast<size_t>(i);
    pt.rows.push_back({m->param_names[i], fmt(r.in.params[k], 6),
                       k < r.in.param_bounds.size() && !r.in.param_bounds[k].empty() ? r.in.param_bounds[k] : "-"});
    r.data["parameters"][m->param_names[i]] = r.in.params[k];
  }
  r.tables.push_back(pt);
  Table ot{"outputs", "Outputs", {"output", "unit"}, {}, "Units from what each output measures (docs/cli.md)."};
  for (int i = 0; i < m.n_outputs(); ++i) {
    const auto k = static_cast<size_t>(i);
    ot.rows.push_back({out_name(r, k), unit_or(r, k)});
    r.data["units"][out_name(r, k)] = unit_or(r, k, "");
  }
  r.tables.push_back(ot);
}

void net_modes(NetReport& r) {
  const sim::ModesResult mr = sim::modes(*r.in.model, r.in.params);
  Table t{"modes", "Modes of the linearisation", {"mode", "frequency_hz", "damping_ratio", "time_constant_s"}, {}, ""};
  if (!mr.ok()) {
    t.note = "No modes: " + mr.message;
  } else {
    int i = 0;
    for (const auto& md : mr.modes) {
      t.rows.push_back({std::to_string(++i), md.oscillatory ? fmt(md.frequency_hz, 6) : "-",
                        md.oscillatory ? fmt(md.damping_ratio, 6) : "-",
                        md.oscillatory ? "-" : fmt(md.time_constant_s, 6)});
      r.data["modes"].push_back({{"frequency_hz", md.frequency_hz},
                                 {"damping_ratio", md.damping_ratio},
                                 {"time_constant_s", md.time_constant_s}});
    }
    t.note = "Eigenvalues of A (as isd modes): oscillatory modes by rising frequency, then real modes.";
  }
  r.tables.push_back(t);
}

void net_rms(NetReport& r) {
  const Model& m = *r.in.model;
  sim::SimOptions so;
  so.duration_s = r.o.sim_duration_s;
  so.dt_s = r.o.dt_s;
  so.seed = r.o.seed;
  r.cov = sim::rms(m, r.in.params, r.o.road, sim::RmsMethod::Covariance, so);
  if (!r.cov.ok() && r.cov.rms.empty())
    throw ReproduceError("rms of '" + m.name() + "': " + sim::to_string(r.cov.status) + ": " + r.cov.message);
  const sim::RmsResult eql = sim::rms(m, r.in.params, r.o.road, sim::RmsMethod::EquivalentLinearization, so);
  const sim::RmsResult simr = sim::rms(m, r.in.params, r.o.road, sim::RmsMethod::Simulation, so);
  Table t{"rms",
          "Stationary RMS under the road",
          {"output", "unit", "covariance", "equivalent-linearization", "simulation", "simulation ±95 %"},
          {},
          ""};
  std::string notes;
  auto col = [&](const sim::RmsResult& x, const char* key, size_t k) -> std::string {
    if (x.rms.size() <= k || !std::isfinite(x.rms[k])) return "-";
    r.data["rms"][key][out_name(r, k)] = x.rms[k];
    return fmt(x.rms[k], 6);
  };
  for (size_t k = 0; k < static_cast<size_t>(m.n_outputs()); ++k) {
    std::string ci = "-";
    if (simr.ci95.size() > k && std::isfinite(simr.ci95[k])) {
      ci = fmt(simr.ci95[k], 3);
      r.data["ci95"][out_name(r, k)] = simr.ci95[k];
    }
    t.rows.push_back({out_name(r, k), unit_or(r, k), col(r.cov, "covariance", k),
                      col(eql, "equivalent-linearization", k), col(simr, "simulation", k), ci});
  }
  const sim::RmsResult* all[] = {&r.cov, &eql, &simr};
  for (const sim::RmsResult* x : all) {
    if (!x->ok()) notes += std::string(sim::to_string(x->method)) + ": " + x->message + ". ";
    for (const auto& n : x->notes) notes += std::string(sim::to_string(x->method)) + ": " + n + ". ";
  }
  t.note = "Road: class " + std::string(1, r.o.road.road_class) + ", " + fmt(r.o.road.speed_m_per_s, 4) +
           " m/s, f0 = " + fmt(r.o.road.f0_hz, 4) + " Hz, G0 = " + fmt(r.o.road.g0(), 4) + " m³, intensity scale " +
           fmt(r.o.road.intensity_scale, 4) + ". Covariance: exact for the linearisation; " +
           "simulation: RK4, dt = " + fmt(so.dt_s, 3) + " s, " + fmt(so.duration_s, 4) + " s after a " +
           fmt(so.transient_s, 3) + " s transient, seed " + std::to_string(so.seed) +
           ", 95 % half-widths from 20 batch means. " + notes;
  r.tables.push_back(t);
}

void net_frequency(NetReport& r) {
  const Model& m = *r.in.model;
  const std::vector<double> f = sim::log_space(r.o.f_from_hz, r.o.f_to_hz, r.o.freq_points);
  std::vector<std::vector<std::complex<double>>> h;
  try {
    if (sim::several_inputs(m))
      h = sim::input_responses(m, r.in.params, r.o.road, f).h.at(0);  // the first track's profile
    else
      h = sim::linear_response(m, r.in.params, f);
    r.psd = sim::output_psd(m, r.in.params, r.o.road, f);
  } catch (const std::exception& e) {
    throw ReproduceError("frequency response of '" + m.name() + "': " + e.what());
  }
  Table peaks{"peaks", "Resonance peaks of |H|", {"output", "peak_hz", "magnitude"}, {}, ""};
  Table band{"psd_band",
             "Variance inside the plotted band",
             {"output", "unit²", "∫PSD df (band)", "covariance RMS²", "share in band"},
             {},
             "∫ of the one-sided PSD over " + fmt(r.o.f_from_hz, 3) + "–" + fmt(r.o.f_to_hz, 3) +
                 " Hz (trapezoids in ln f): the share of each output's variance the plots show."};
  for (size_t o = 0; o < static_cast<size_t>(m.n_outputs()); ++o) {
    const std::string name = out_name(r, o), u = unit_or(r, o, "");
    std::vector<double> mag(f.size());
    Figure fig;
    fig.name = "freq_" + std::to_string(o + 1) + "_" + name;
    fig.width = 1320;
    fig.height = 420;
    fig.caption = name +
                  ": frequency response per unit road displacement (magnitude and phase) and its PSD under "
                  "the road; ◆ peaks.";
    std::vector<std::vector<double>> rows, pk;
    for (size_t i = 0; i < f.size(); ++i) {
      mag[i] = std::abs(h[o][i]);
      rows.push_back({f[i], mag[i], std::arg(h[o][i]) * kDeg, r.psd[o][i]});
    }
    double integral = 0;
    for (size_t i = 1; i < f.size(); ++i)
      integral += 0.5 * (r.psd[o][i] * f[i] + r.psd[o][i - 1] * f[i - 1]) * std::log(f[i] / f[i - 1]);
    for (const auto& p : sim::find_peaks(f, mag)) {
      peaks.rows.push_back({name, fmt(p.frequency_hz, 5), fmt(p.magnitude, 5)});
      pk.push_back({p.frequency_hz, p.magnitude});
      r.data["peaks"][name].push_back({{"frequency_hz", p.frequency_hz}, {"magnitude", p.magnitude}});
    }
    const double cov2 = r.cov.rms.size() > o ? r.cov.rms[o] * r.cov.rms[o] : NAN;
    band.rows.push_back({name, u.empty() ? "-" : "(" + u + ")²", fmt(integral, 5), fmt(cov2, 5),
                         std::isfinite(cov2) && cov2 > 0 ? pct(100.0 * integral / cov2) + " %" : "-"});
    r.data["psd_band_integral"][name] = integral;
    fig.blocks = {rows, pk.empty() ? std::vector<std::vector<double>>{{f[0], mag[0]}} : pk};
    const std::string per = u.empty() ? "" : " (" + u + " per m)";
    const std::string label = gp_literal(name);  // the figure's text; `name` stays the data's key
    Panel pm{"|H| of " + label, "frequency f (Hz)", "|" + label + "/q|" + per, true, true, {}, {}};
    pm.series = {{0, "1:2", "", kNetLine}};
    if (!pk.empty()) pm.series.push_back({1, "1:2", "", "points pt 13 ps 1.3 lc rgb 'black'"});
    Panel pp{"phase of " + label, "frequency f (Hz)", "phase (deg)", true, false, {{0, "1:3", "", kNetLine}}, {}};
    pp.extra = {"set yrange [-180:180]", "set ytics 90"};
    Panel ps{"PSD of " + label,
             "frequency f (Hz)",
             "one-sided PSD" + (u.empty() ? "" : " ((" + u + ")²/Hz)"),
             true,
             true,
             {{0, "1:4", "", kNetPsd}},
             {}};
    fig.panels = {pm, pp, ps};
    for (auto& pn : fig.panels) pn.extra.push_back("unset key");  // one curve a panel: the title names it
    r.figs.push_back(fig);
  }
  peaks.note = "Local maxima of |H| on " + std::to_string(f.size()) + " log-spaced points " + fmt(r.o.f_from_hz, 3) +
               "–" + fmt(r.o.f_to_hz, 3) + " Hz, refined by a parabola (as isd freq).";
  if (sim::several_inputs(m)) peaks.note += " Responses to the first track's profile (every road of it, delayed).";
  if (peaks.rows.empty()) peaks.rows.push_back({"(none)", "-", "-"});
  r.tables.push_back(peaks);
  r.tables.push_back(band);
  net_hinf(r);
}

void net_hinf(NetReport& r) {
  // The exact H∞ norm from every input (isd hinf, sim/hinf.h): the peak the sampled curves above
  // approximate, certified, with its frequency; a refusal (unstable, delayed roads) says why.
  const Model& m = *r.in.model;
  std::vector<std::string> inputs = sim::hinf_input_names(m);
  const bool one = inputs.empty();
  if (one) inputs = {"road"};
  Table t{"hinf",
          "H∞ norms: the peak of |G(jω)| from each input to each output",
          {"input", "output", "H∞", "unit", "at (Hz)"},
          {},
          ""};
  bool linearised = false;
  int solves = 0;
  for (size_t i = 0; i < inputs.size(); ++i) {
    const sim::HinfResult h = sim::hinf(m, r.in.params, one ? -1 : static_cast<int>(i), r.o.road);
    const std::string from = h.from.empty() ? inputs[i] : h.from;
    const bool force = !one && static_cast<int>(i) >= m->n_tracks;
    if (!h.ok()) {
      t.rows.push_back({from, "(every output)", "refused", "-", "-"});
      t.note += "From " + from + ": " + h.message + " ";
      r.data["hinf"][from]["refused"] = h.message;
      continue;
    }
    linearised = linearised || h.linearised;
    solves += h.eigen_solves;
    for (size_t o = 0; o < static_cast<size_t>(m.n_outputs()); ++o) {
      const std::string name = out_name(r, o), u = unit_or(r, o, "");
      const std::string unit = u.empty() ? "-" : u + (force ? " per N" : " per m");
      t.rows.push_back({from, name, fmt(h.value[o], 6), unit, fmt(h.frequency_hz[o], 5)});
      r.data["hinf"][from][name] = {{"hinf", h.value[o]}, {"frequency_hz", h.frequency_hz[o]}};
    }
  }
  t.note += "Exact norms, certified to a relative 1e-9 by " + std::to_string(solves) +
            " Hamiltonian eigenvalue solves (as isd hinf); a road's quantity is its profile's displacement, a "
            "force's is newtons." +
            (linearised ? " The network is nonlinear: these are the norms of its linearisation at the static "
                          "equilibrium."
                        : "");
  r.tables.push_back(t);
}

void net_time(NetReport& r) {
  const Model& m = *r.in.model;
  sim::SimOptions so;
  so.duration_s = r.o.history_s;
  so.dt_s = r.o.dt_s;
  so.seed = r.o.seed;
  const int decimate = std::max(1, static_cast<int>(r.o.history_s / r.o.dt_s / 2000));
  const sim::TimeHistory th = sim::simulate(m, r.in.params, r.o.road, so, decimate);
  if (!th.rms.ok()) {  // e.g. a --dt above RK4's limit, or dynamics that use q̈: said on the page
    r.time_note = std::string("No time histories: ") + sim::to_string(th.rms.status) + ": " + th.rms.message;
    return;
  }
  Figure fig;
  fig.name = "time_histories";
  fig.width = 1200;
  fig.height = 260 * (m.n_outputs() + 1);
  fig.caption = "Time histories under one realisation of the road (seed " + std::to_string(so.seed) + ", " +
                fmt(so.duration_s, 3) + " s after a " + fmt(so.transient_s, 3) + " s transient).";
  std::vector<std::vector<double>> rows;
  for (size_t k = 0; k < th.t.size(); ++k) {
    std::vector<double> row{th.t[k], th.q[k]};
    for (const auto& y : th.y) row.push_back(y[k]);
    rows.push_back(row);
  }
  fig.blocks = {rows};
  fig.panels.push_back({"road", "t (s)", "q (m)", false, false, {{0, "1:2", "", kNetRoad}}, {}});
  for (size_t o = 0; o < th.y.size(); ++o) {
    const std::string u = unit_or(r, o, "");
    fig.panels.push_back({gp_literal(out_name(r, o)),
                          "t (s)",
                          gp_literal(out_name(r, o)) + (u.empty() ? "" : " (" + u + ")"),
                          false,
                          false,
                          {{0, "1:" + std::to_string(o + 3), "", kNetLine}},
                          {}});
  }
  for (auto& pn : fig.panels) pn.extra.push_back("unset key");
  fig.stacked = true;
  r.figs.push_back(fig);
}

}  // namespace detail
}  // namespace isd::report
