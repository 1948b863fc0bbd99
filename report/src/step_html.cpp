// Steps 11–13: the files — tables/*.csv and the figures (gnuplot), then report.html (which
// embeds the drawn PNGs), then summary.json.
#include "run.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace isd::report::detail {

void step_write_artifacts(Run& r) {
  r.log("writing " + std::to_string(r.tables.size()) + " tables and drawing " + std::to_string(r.figs.size()) +
        " figures with gnuplot");
  fs::create_directories(r.dir / "tables");
  fs::create_directories(r.dir / "figures");
  for (const auto& t : r.tables) write_csv(t, r.dir / "tables" / (t.name + ".csv"));
  for (const auto& f : r.figs) write_figure_sources(f, r.dir / "figures");
  draw_figures(r.figs, r.dir / "figures", r.o.gnuplot, static_cast<int>(r.threads));
}

namespace {

std::string figure_html(const Run& r, const Figure& f) {
  std::ostringstream h;
  h << "<figure id=\"" << f.name << "\"><img alt=\"" << html_escape(f.caption) << "\" width=\"" << f.width
    << "\" height=\"" << f.height << "\" src=\"data:image/png;base64,"
    << base64_file(r.dir / "figures" / (f.name + ".png")) << "\">"
    << "<figcaption>" << html_escape(f.caption) << " <a href=\"figures/" << f.name
    << ".svg\">SVG</a> · <a href=\"figures/" << f.name << ".png\">PNG</a> · <a href=\"figures/src/" << f.name
    << ".gp\">gnuplot script</a></figcaption></figure>\n";
  return h.str();
}

/// Every figure whose name contains `part`, in run order.
std::string figures_with(const Run& r, const std::string& part) {
  std::string s;
  for (const auto& f : r.figs)
    if (f.name.find(part) != std::string::npos) s += figure_html(r, f);
  return s;
}

/// The column `name` of table t's row (empty when the table has no such column).
std::string cell(const Table& t, const std::vector<std::string>& row, const std::string& name) {
  for (size_t i = 0; i < t.columns.size() && i < row.size(); ++i)
    if (t.columns[i] == name) return row[i];
  return "";
}

std::string caption_html(const Table& t) {
  return "<caption>" + html_escape(t.title) + " <a class=\"csv\" href=\"tables/" + t.name +
         ".csv\">(CSV, every column)</a></caption>\n";
}

std::string note_html(const Table& t) {
  return t.note.empty() ? std::string() : "<figcaption>" + html_escape(t.note) + "</figcaption>";
}

/// Table 4 or 5 laid out as the paper's: one row per output, the designs across, each with its
/// decrease from the passive suspension (paper / ours). The CSV keeps the flat columns.
std::string paper_table_html(const Table& t) {
  std::ostringstream h;
  h << "<figure class=\"table\" id=\"" << t.name << "\"><table>\n" << caption_html(t);
  h << "<thead><tr><th rowspan=\"2\">output</th><th colspan=\"2\">passive</th><th colspan=\"3\">linear ISD</th>"
       "<th colspan=\"3\">nonlinear ISD</th><th colspan=\"2\">the paper's designs, our models</th></tr>\n"
       "<tr><th>paper</th><th>ours</th><th>paper</th><th>ours</th><th>decrease paper / ours</th><th>paper</th>"
       "<th>ours (± 95 %)</th><th>decrease paper / ours</th><th>linear</th><th>nonlinear (± 95 %)</th></tr></thead>\n"
       "<tbody>\n";
  auto with_ci = [&](const std::vector<std::string>& row, const std::string& v, const std::string& ci) {
    const std::string c = cell(t, row, ci);
    return html_escape(cell(t, row, v)) + (c.empty() || c == "nan" ? "" : " ± " + html_escape(c));
  };
  auto both = [&](const std::vector<std::string>& row, const std::string& a, const std::string& b) {
    const std::string x = cell(t, row, a), y = cell(t, row, b);
    return x.empty() && y.empty() ? std::string() : html_escape(x) + " % / " + html_escape(y) + " %";
  };
  for (const auto& row : t.rows) {
    const std::string unit = cell(t, row, "unit");
    h << "<tr><th>" << html_escape(cell(t, row, "output"))
      << (unit.empty() || unit == "-" ? "" : " (" + html_escape(unit) + ")") << "</th><td>"
      << html_escape(cell(t, row, "passive_paper")) << "</td><td>" << html_escape(cell(t, row, "passive_ours"))
      << "</td><td>" << html_escape(cell(t, row, "linear_paper")) << "</td><td>"
      << html_escape(cell(t, row, "linear_ours")) << "</td><td>"
      << both(row, "linear_decrease_paper_pct", "linear_decrease_ours_pct") << "</td><td>"
      << html_escape(cell(t, row, "nonlinear_paper")) << "</td><td>"
      << with_ci(row, "nonlinear_ours", "nonlinear_ours_ci95") << "</td><td>"
      << both(row, "nonlinear_decrease_paper_pct", "nonlinear_decrease_ours_pct") << "</td><td>"
      << html_escape(cell(t, row, "paper_linear_design_ours")) << "</td><td>"
      << with_ci(row, "paper_nonlinear_design_ours", "paper_nonlinear_design_ci95") << "</td></tr>\n";
  }
  h << "</tbody></table>\n" << note_html(t) << "</figure>\n";
  return h.str();
}

/// The resonance peaks as a pivot: one row per layout, design and method, one column per output,
/// each cell its peaks "f Hz (|H|)".
std::string peaks_pivot_html(const Table& t) {
  std::vector<std::string> outputs, designs;
  std::map<std::pair<std::string, std::string>, std::string> cells;
  auto add_unique = [](std::vector<std::string>& v, const std::string& x) {
    if (std::find(v.begin(), v.end(), x) == v.end()) v.push_back(x);
  };
  for (const auto& row : t.rows) {
    const std::string design = cell(t, row, "layout") + " · " + cell(t, row, "design") + " · " + cell(t, row, "method");
    const std::string output = cell(t, row, "output");
    add_unique(designs, design);
    add_unique(outputs, output);
    std::string& c = cells[{design, output}];
    c += (c.empty() ? "" : ", ") + cell(t, row, "peak_hz") + " Hz (" + cell(t, row, "magnitude") + ")";
  }
  std::ostringstream h;
  h << "<figure class=\"table\" id=\"" << t.name << "\"><table>\n" << caption_html(t) << "<thead><tr><th>design</th>";
  for (const auto& o : outputs) h << "<th>" << html_escape(o) << " peaks: frequency (|H|)</th>";
  h << "</tr></thead>\n<tbody>\n";
  for (const auto& d : designs) {
    h << "<tr><th>" << html_escape(d) << "</th>";
    for (const auto& o : outputs) {
      const auto it = cells.find({d, o});
      h << "<td>" << (it == cells.end() ? "" : html_escape(it->second)) << "</td>";
    }
    h << "</tr>\n";
  }
  h << "</tbody></table>\n" << note_html(t) << "</figure>\n";
  return h.str();
}

/// Five lines above the findings: the road the paper's tables need, each layout's optimum against the
/// paper's designs, what ε does, and whether the optimum is a usable suspension.
/// Text written with `backticks` around commands (html-escaped already) as <code> spans, so the page
/// shows no literal backticks; an unpaired backtick stays as it is.
std::string code_spans(const std::string& escaped) {
  std::string out;
  size_t i = 0;
  while (i < escaped.size()) {
    const size_t a = escaped.find('`', i);
    const size_t b = a == std::string::npos ? a : escaped.find('`', a + 1);
    if (b == std::string::npos) return out + escaped.substr(i);
    out += escaped.substr(i, a - i) + "<code>" + escaped.substr(a + 1, b - a - 1) + "</code>";
    i = b + 1;
  }
  return out;
}

std::string summary_html(const Run& r) {
  std::vector<std::string> lines;
  auto ci = [](double h) { return std::isfinite(h) ? " ± " + fmt(h, 2) : std::string(); };
  const json& cal = r.summary.value("calibration", json::object());
  std::string road = "Road: the paper's tables are matched with intensity scale s = " + fmt(r.road.intensity_scale, 4) +
                     " and f0 = " + fmt(r.road.f0_hz, 3) + " Hz";
  if (cal.contains("max_relative_residual"))
    road += " (largest residual " + fmt(100 * cal["max_relative_residual"].get<double>(), 2) + " %)";
  lines.push_back(road + ", not with Table 1's f0 = 0.01 Hz.");
  for (const Layout& L : r.layouts)
    lines.push_back(std::string(L.key == "parallel" ? "Parallel" : "Series") + " ISD: our optima J = " +
                    fmt(L.ours_lin.J, 6) + " (linear) and " + fmt(L.ours_nl.J, 6) + ci(L.ours_nl.J_ci95) +
                    " (nonlinear), the paper's designs under our models " + fmt(L.paper_lin.J, 6) + " and " +
                    fmt(L.paper_nl.J, 6) + ci(L.paper_nl.J_ci95) + " (J < 1: better than passive).");
  const double ppm = r.summary.value("eps_sweep_max_change_ppm_eql", std::nan(""));
  lines.push_back(
      "The cubic spring: moving ε over 0…1 changes no RMS of the paper's and our nonlinear designs by more "
      "than " +
      fmt(ppm, 3) + " ppm; the paper's nonlinear designs are linear designs with other k1, b, c.");
  bool at_bound = false;
  for (const Layout& L : r.layouts)
    for (const auto& b : L.ours_lin.bounds) at_bound = at_bound || (b.name == "k1" && b.position < 0.01);
  lines.push_back(at_bound ? "The paper's problem is ill-posed: our optimum puts k1 at its lower bound (a suspension "
                             "without a spring); `isd optimize --max-static-deflection 0.25 --min-body-frequency 1` "
                             "adds the missing constraints."
                           : "Our optima keep k1 inside its bounds.");
  std::string h = "<h2 id=\"summary\">Summary</h2>\n<ol class=\"summary\">\n";
  for (const auto& l : lines) h += "<li>" + code_spans(html_escape(l)) + "</li>\n";
  return h + "</ol>\n";
}

/// The page's sections 1–7, in the order of the paper.
void sections(const Run& r, std::ostringstream& h) {
  h << "<h2 id=\"calibration\">1. Calibration and road</h2>\n";
  for (const auto& t : r.tables)
    if (t.name.rfind("calibration", 0) == 0) h << table_html(t);
  h << figures_with(r, "fig02_");
  h << "<h2 id=\"baseline\">2. Passive baseline</h2>\n" << table_html(r.table("passive"));
  h << "<h2 id=\"tables\">3. Tables 3, 4 and 5</h2>\n"
    << table_html(r.table("table3_designs")) << paper_table_html(r.table("table4_parallel"))
    << paper_table_html(r.table("table5_series")) << table_html(r.table("cubic_term"));
  h << "<h2 id=\"time\">4. Time histories (Figs. 3–8)</h2>\n";
  for (int n = 3; n <= 8; ++n) h << figures_with(r, "fig0" + std::to_string(n) + "_");
  h << "<h2 id=\"frequency\">5. Frequency responses (Figs. 9–11)</h2>\n";
  for (int n = 9; n <= 11; ++n) h << figures_with(r, (n < 10 ? "fig0" : "fig") + std::to_string(n) + "_");
  h << peaks_pivot_html(r.table("resonance_peaks"));
  h << "<h2 id=\"eps\">6. ε sweeps (Figs. 12–17)</h2>\n";
  for (int n = 12; n <= 17; ++n) h << figures_with(r, "fig" + std::to_string(n) + "_");
  h << table_html(r.table("eps_sweep"));
  h << "<h2 id=\"pareto\">7. Pareto fronts</h2>\n";
  h << figures_with(r, "_pareto_");
  h << table_html(r.table("pareto"));
}

}  // namespace

void step_html(Run& r) {
  const ReproduceOptions& o = r.o;
  const sim::RoadSpec& road = r.road;
  std::ostringstream h;
  h << kHtmlHead;
  h << "<h1>Reproduction of “Performance Analysis of Nonlinear Stiffness Suspension Based on Multi-Objective "
       "Optimization” (Feng et al., Machines 2025, 13, 1011)</h1>\n";
  h << "<p class=\"meta\">Generated by <code>isd reproduce</code> " << html_escape(build_versions()["isd"]) << " on "
    << iso_time() << ", seed " << o.seed << (o.quick ? ", <strong>quick smoke run (not converged)</strong>" : "")
    << ". Road: class " << road.road_class << ", " << fmt(road.speed_m_per_s, 3) << " m/s, G0 = " << fmt(road.g0(), 3)
    << " m³, f0 = " << fmt(road.f0_hz, 3) << " Hz, s = " << fmt(road.intensity_scale, 4)
    << ". Every number on this page was computed in this run; the settings are in <code>summary.json</code>.</p>\n";
  if (!o.network_drawings.empty()) {
    h << "<h2 id=\"networks\">Networks</h2>\n<div class=\"networks\" "
         "style=\"display:flex;flex-wrap:wrap;gap:1em;align-items:flex-end\">\n";
    for (const auto& [name, svg] : o.network_drawings)
      h << "<figure class=\"schematic\" style=\"margin:0\" title=\"" << html_escape(name) << "\">" << svg
        << "</figure>\n";
    h << "</div>\n";
  }
  h << summary_html(r);
  h << "<h2 id=\"findings\">Findings</h2>\n<ul class=\"findings\">\n";
  for (const auto& f : r.findings) h << "<li>" << f << "</li>\n";
  h << "</ul>\n";
  sections(r, h);
  h << "<h2 id=\"settings\">8. Settings</h2>\n<p class=\"meta\">Models: passive — " << html_escape(r.passive.source)
    << "; parallel_isd — " << html_escape(r.layouts[0].lm.source) << "; series_isd — "
    << html_escape(r.layouts[1].lm.source) << ". Tools: " << html_escape(r.gnuplot_version) << "; ";
  for (const auto& [k, v] : build_versions()) h << html_escape(k) << " " << html_escape(v) << "; ";
  h << "threads " << r.threads << ".</p>\n</body></html>\n";
  std::ofstream os(r.dir / "report.html");
  os << h.str();
  if (!os) throw ReproduceError("cannot write report.html");
}

ReproduceResult step_summary(Run& r) {
  const RunSizes& z = r.z;
  json& summary = r.summary;
  ReproduceResult result;
  result.n_figures = static_cast<int>(r.figs.size());
  result.n_tables = static_cast<int>(r.tables.size());
  result.elapsed_s = r.log.elapsed();
  summary["versions"] = build_versions();
  summary["versions"]["gnuplot"] = r.gnuplot_version;
  summary["sizes"] = {{"ga_population", z.ga_population},
                      {"ga_generations", z.ga_generations},
                      {"nsga2_population", z.nsga_population},
                      {"nsga2_generations", z.nsga_generations},
                      {"calibration_population", z.cal_population},
                      {"calibration_generations", z.cal_generations},
                      {"eval_duration_s", z.eval_duration_s},
                      {"sweep_duration_s", z.sweep_duration_s},
                      {"sweep_points", z.sweep_points},
                      {"freq_points", z.freq_points},
                      {"dt_s", z.dt_s}};
  summary["figures"] = json::array();
  for (const auto& f : r.figs) summary["figures"].push_back(f.name);
  summary["tables"] = json::array();
  for (const auto& t : r.tables) summary["tables"].push_back(t.name);
  summary["findings"] = r.findings;
  summary["elapsed_s"] = result.elapsed_s;
  summary["rerun"] = std::string("isd reproduce --seed ") + std::to_string(r.o.seed) + (r.o.quick ? " --quick" : "");
  std::ofstream js(r.dir / "summary.json");
  js << summary.dump(2) << "\n";
  if (!js) throw ReproduceError("cannot write summary.json");
  return result;
}

}  // namespace isd::report::detail
