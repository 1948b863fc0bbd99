// `isd report NET`: the optimum section, the page, summary.json, and the run (network_report.h).
#include "network_report_internal.h"

#include "isd/report/reproduce.h"
#include "isd/support/files.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <thread>

namespace isd::report {
namespace detail {

extern const char* const kHtmlHead;

void net_optimum(NetReport& r) {
  if (!r.in.optimum) return;
  const optim::OptimizeResult& opt = *r.in.optimum;
  Table best{"optimum", "Optimum of the file's design problem", {"quantity", "value"}, {}, ""};
  for (const auto& [k, v] : opt.best) best.rows.push_back({"parameter " + k, fmt(v, 6)});
  for (size_t i = 0; i < opt.objective_names.size() && i < opt.objectives.size(); ++i)
    best.rows.push_back({"objective " + opt.objective_names[i], fmt(opt.objectives[i], 6)});
  for (size_t i = 0; i < opt.outputs.size() && i < opt.rms.size(); ++i)
    best.rows.push_back({"rms " + opt.outputs[i], fmt(opt.rms[i], 6)});
  for (size_t i = 0; i < opt.constraint_texts.size() && i < opt.constraint_value.size(); ++i)
    best.rows.push_back({"constraint " + opt.constraint_texts[i],
                         fmt(opt.constraint_value[i], 6) + (opt.constraint_satisfied[i] ? " (met)" : " (violated)")});
  best.rows.push_back({"feasible", opt.feasible ? "yes" : "no"});
  best.note = "Algorithm " + opt.algorithm + ", method " + opt.method + ", " + std::to_string(opt.evaluations) +
              " evaluations over " + std::to_string(opt.generations) + " generations (as isd optimize).";
  r.tables.push_back(best);
  auto& jd = r.data["optimum"];
  jd["algorithm"] = opt.algorithm;
  for (const auto& [k, v] : opt.best) jd["best"][k] = v;
  for (size_t i = 0; i < opt.objective_names.size() && i < opt.objectives.size(); ++i)
    jd["objectives"][opt.objective_names[i]] = opt.objectives[i];
  jd["feasible"] = opt.feasible;
  if (opt.pareto.empty()) return;
  // The front: feasible members only (an infeasible design is no trade-off anyone can build).
  Table front{"pareto", "Pareto front (feasible members)", {"#"}, {}, ""};
  std::vector<std::string> vars;
  for (const auto& [k, v] : opt.pareto.front().params) vars.push_back(k), front.columns.push_back(k);
  for (const auto& n : opt.objective_names) front.columns.push_back(n);
  std::vector<std::vector<double>> pts;
  int i = 0, dropped = 0;
  jd["pareto"] = nlohmann::ordered_json::array();
  for (const auto& p : opt.pareto) {
    if (!p.feasible) {
      ++dropped;
      continue;
    }
    std::vector<std::string> row{std::to_string(++i)};
    for (const auto& k : vars) row.push_back(fmt(p.params.at(k), 5));
    for (double v : p.objectives) row.push_back(fmt(v, 5));
    front.rows.push_back(row);
    if (p.objectives.size() >= 2) pts.push_back({p.objectives[0], p.objectives[1]});
    jd["pareto"].push_back({{"params", p.params}, {"objectives", p.objectives}});
  }
  front.note = std::to_string(i) + " feasible members" +
               (dropped ? ", " + std::to_string(dropped) + " infeasible left off" : std::string()) + ".";
  r.tables.push_back(front);
  if (pts.size() >= 2 && opt.objective_names.size() >= 2) {
    std::sort(pts.begin(), pts.end());
    Figure fig;
    fig.name = "pareto";
    fig.width = 760;
    fig.height = 560;
    fig.caption = "Pareto front of the file's first two objectives (feasible members).";
    fig.blocks = {pts};
    fig.panels.push_back({"Pareto front",
                          opt.objective_names[0],
                          opt.objective_names[1],
                          false,
                          false,
                          {{0, "1:2", "", "linespoints pt 7 ps 0.8 lc rgb '#1f77b4'"}},
                          {"unset key"}});
    r.figs.push_back(fig);
  }
}

namespace {

std::string figure_html(const NetReport& r, const Figure& f) {
  std::ostringstream h;
  h << "<figure id=\"fig-" << f.name << "\"><img alt=\"" << html_escape(f.caption) << "\" width=\"" << f.width
    << "\" height=\"" << f.height << "\" src=\"data:image/png;base64,"
    << base64_file(r.dir / "figures" / (f.name + ".png")) << "\"><figcaption>" << html_escape(f.caption)
    << " <a href=\"figures/" << f.name << ".svg\">SVG</a></figcaption></figure>\n";
  return h.str();
}

std::string table_named(const NetReport& r, const std::string& name) {
  for (const auto& t : r.tables)
    if (t.name == name) return table_html(t);
  return "";
}

std::string figures_from(const NetReport& r, const std::string& prefix) {
  std::string s;
  for (const auto& f : r.figs)
    if (f.name.rfind(prefix, 0) == 0) s += figure_html(r, f);
  return s;
}

}  // namespace

void net_page(NetReport& r) {
  fs::create_directories(r.dir / "tables");
  fs::create_directories(r.dir / "figures");
  for (const auto& t : r.tables) write_csv(t, r.dir / "tables" / (t.name + ".csv"));
  for (const auto& f : r.figs) write_figure_sources(f, r.dir / "figures");
  draw_figures(r.figs, r.dir / "figures", r.o.gnuplot,
               static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));

  const Model& m = *r.in.model;
  std::string head = kHtmlHead;
  const auto t0 = head.find("<title>"), t1 = head.find("</title>");
  head.replace(t0, t1 + 8 - t0, "<title>isd report — " + html_escape(m.name()) + "</title>");
  std::ostringstream h;
  h << head << "<h1>isd report: " << html_escape(m.name()) << "</h1>\n<p class=\"meta\">" << html_escape(r.in.file)
    << " · made by <code>" << html_escape(r.in.command_line) << "</code></p>\n";
  h << "<h2 id=\"drawing\">1. Drawing</h2>\n"
    << (r.in.schematic_svg.empty() ? "<p>(no drawing)</p>"
                                   : "<div class=\"schematic\">" + r.in.schematic_svg + "</div>")
    << "\n";
  h << "<h2 id=\"model\">2. Model</h2>\n"
    << table_named(r, "parameters") << table_named(r, "outputs") << table_named(r, "states");
  h << "<h2 id=\"modes\">3. Modes</h2>\n" << table_named(r, "modes");
  h << "<h2 id=\"rms\">4. RMS under the road</h2>\n" << table_named(r, "rms");
  h << "<h2 id=\"frequency\">5. Frequency responses and PSDs</h2>\n"
    << figures_from(r, "freq_") << table_named(r, "peaks") << "<h3 id=\"hinf\">H∞ norms</h3>\n"
    << table_named(r, "hinf") << "<h3 id=\"psd\">Output PSDs</h3>\n"
    << table_named(r, "psd_band");
  h << "<h2 id=\"time\">6. Time histories</h2>\n" << figures_from(r, "time_");
  if (!r.time_note.empty()) h << "<p>" << html_escape(r.time_note) << "</p>\n";
  if (r.in.optimum)
    h << "<h2 id=\"optimum\">7. Optimum</h2>\n"
      << table_named(r, "optimum") << table_named(r, "pareto") << figures_from(r, "pareto");
  // Every number at full precision, for scripts and the tests ("</" escaped inside <script>).
  std::string data = r.data.dump();
  for (size_t p = 0; (p = data.find("</", p)) != std::string::npos; p += 3) data.replace(p, 2, "<\\/");
  h << "<script type=\"application/json\" id=\"isd-data\">" << data << "</script>\n</body></html>\n";
  support::write_file((r.dir / "report.html").string(), h.str());
  support::write_file((r.dir / "summary.json").string(), r.data.dump(2) + "\n");
}

}  // namespace detail

namespace fs = std::filesystem;

NetworkReportResult write_network_report(const NetworkReportInput& in, const NetworkReportOptions& o) {
  if (in.model == nullptr) throw std::invalid_argument("report: no model");
  if (o.out_dir.empty()) throw std::invalid_argument("report: the output directory is empty");
  {
    fs::path out = fs::absolute(o.out_dir).lexically_normal();
    if (!out.has_filename()) out = out.parent_path();
    support::check_replaceable_dir(out);  // before any work: never replace a directory isd did not make
  }
  o.road.validate();
  const std::string gp = check_gnuplot(o.gnuplot);
  support::OutputDir dir(o.out_dir);
  detail::NetReport r{in, o, dir.path(), {}, {}, {}, {}, {}, {}};
  r.data["network"] = in.model->name();
  r.data["file"] = in.file;
  r.data["road"] = {{"class", std::string(1, o.road.road_class)},
                    {"speed_m_per_s", o.road.speed_m_per_s},
                    {"g0_m3", o.road.g0()},
                    {"f0_hz", o.road.f0_hz},
                    {"intensity_scale", o.road.intensity_scale}};
  r.data["gnuplot"] = gp;
  using Step = void (*)(detail::NetReport&);
  const std::pair<const char*, Step> steps[] = {{"model", detail::net_model},
                                                {"modes", detail::net_modes},
                                                {"rms by every method", detail::net_rms},
                                                {"frequency responses and PSDs", detail::net_frequency},
                                                {"time histories", detail::net_time},
                                                {"optimum", detail::net_optimum},
                                                {"tables, figures (gnuplot) and the page", detail::net_page}};
  for (const auto& [what, step] : steps) {
    if (o.progress) o.progress(what);
    step(r);
    if (o.should_stop && o.should_stop()) throw Interrupted();
  }
  dir.commit();
  NetworkReportResult res;
  res.report_html = (dir.final_path() / "report.html").string();
  res.n_figures = static_cast<int>(r.figs.size());
  res.n_tables = static_cast<int>(r.tables.size());
  return res;
}

}  // namespace isd::report
