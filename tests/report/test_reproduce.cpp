// Smoke test of `isd reproduce --quick`: every file exists, the tables have their columns,
// summary.json parses and names what the page shows, the page references every figure, a rerun
// with the same seed gives the same tables, and a missing gnuplot fails before anything is written.
#include "isd/report/reproduce.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <array>
#include <vector>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream is(p, std::ios::binary);
  std::ostringstream os;
  os << is.rdbuf();
  return os.str();
}

std::string first_line(const fs::path& p) {
  std::ifstream is(p);
  std::string line;
  std::getline(is, line);
  return line;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("isd-report-test-" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

isd::report::ReproduceOptions quick_options(const fs::path& out) {
  isd::report::ReproduceOptions o;
  o.out_dir = out.string();
  o.seed = 7;
  o.quick = true;
  o.threads = 2;
  o.log = &std::cerr;  // progress, as `isd reproduce` prints it
  return o;
}

void check_WritesEveryTopLevelFileAndNoTemporaryDirectory(const fs::path* out_,
                                                          const isd::report::ReproduceResult* result_) {
  (void)result_;
  EXPECT_TRUE(fs::is_regular_file(*out_ / "report.html"));
  EXPECT_TRUE(fs::is_regular_file(*out_ / "summary.json"));
  EXPECT_TRUE(fs::is_directory(*out_ / "tables"));
  EXPECT_TRUE(fs::is_directory(*out_ / "figures"));
  for (const auto& e : fs::directory_iterator(out_->parent_path()))
    EXPECT_EQ(e.path().filename().string().find("tmp"), std::string::npos) << e.path();
  EXPECT_GE(result_->n_figures, 18);
}

void check_TablesHaveTheExpectedColumns(const fs::path* out_, const isd::report::ReproduceResult* result_) {
  (void)result_;
  const std::map<std::string, std::vector<std::string>> must{
      {"passive", {"output", "paper", "ours_covariance", "diff_pct"}},
      {"table3_designs", {"layout", "spring", "parameter", "paper", "ours"}},
      {"table4_parallel",
       {"output", "passive_paper", "passive_ours", "linear_paper", "linear_ours", "linear_decrease_ours_pct",
        "nonlinear_paper", "nonlinear_ours", "nonlinear_ours_ci95", "paper_nonlinear_design_ours"}},
      {"table5_series", {"output", "linear_paper", "linear_ours", "nonlinear_ours", "nonlinear_decrease_paper_pct"}},
      {"calibration", {"quantity", "value"}},
      {"cubic_term", {"layout", "design", "rms_cubic_over_rms_linear"}},
      {"resonance_peaks", {"layout", "design", "method", "output", "peak_hz"}},
      {"eps_sweep", {"layout", "design", "eps", "BA_sim", "BA_ci95", "BA_eql"}},
      {"pareto", {"layout", "k1", "b", "c", "BA", "SWS", "DTL"}}};
  for (const auto& [name, cols] : must) {
    const fs::path f = *out_ / "tables" / (name + ".csv");
    ASSERT_TRUE(fs::is_regular_file(f)) << f;
    const std::string header = "," + first_line(f) + ",";
    for (const auto& c : cols) EXPECT_NE(header.find("," + c + ","), std::string::npos) << name << " lacks " << c;
    // Three output rows (plus J) in the RMS tables.
    if (name.rfind("table4", 0) == 0 || name.rfind("table5", 0) == 0) {
      const std::string body = slurp(f);
      for (const char* o : {"\nBA,", "\nSWS,", "\nDTL,", "\nJ,"})
        EXPECT_NE(body.find(o), std::string::npos) << name << o;
      EXPECT_EQ(body.find("nan"), std::string::npos) << name << " has a NaN:\n" << body;
    }
  }
}

void check_SummaryParsesAndRecordsSettingsAndVersions(const fs::path* out_,
                                                      const isd::report::ReproduceResult* result_) {
  (void)result_;
  const auto j = nlohmann::json::parse(slurp(*out_ / "summary.json"));
  EXPECT_EQ(j.at("settings").at("seed").get<int>(), 7);
  EXPECT_TRUE(j.at("settings").at("quick").get<bool>());
  EXPECT_NE(j.at("versions").at("gnuplot").get<std::string>().find("gnuplot"), std::string::npos);
  EXPECT_FALSE(j.at("versions").at("compiler").get<std::string>().empty());
  EXPECT_FALSE(j.at("versions").at("isd").get<std::string>().empty());
  EXPECT_GT(j.at("road").at("intensity_scale").get<double>(), 0.0);
  EXPECT_GT(j.at("road").at("f0_hz").get<double>(), 0.0);
  EXPECT_TRUE(j.at("calibration").contains("estimates"));
  EXPECT_FALSE(j.at("findings").empty());
  for (const char* layout : {"parallel", "series"}) EXPECT_EQ(j.at("layouts").at(layout).at("designs").size(), 4u);
  // Every table and figure summary.json names exists.
  for (const auto& t : j.at("tables"))
    EXPECT_TRUE(fs::is_regular_file(*out_ / "tables" / (t.get<std::string>() + ".csv")));
  for (const auto& f : j.at("figures")) {
    for (const char* ext : {".png", ".svg"}) {
      const fs::path p = *out_ / "figures" / (f.get<std::string>() + ext);
      ASSERT_TRUE(fs::is_regular_file(p)) << p;
      EXPECT_GT(fs::file_size(p), 1000u) << p;
    }
    EXPECT_TRUE(fs::is_regular_file(*out_ / "figures" / "src" / (f.get<std::string>() + ".gp")));
  }
}

/// A table's caption and note on the page name only columns that the page's table shows: a
/// snake_case word (a CSV column's style) in them must be one of the table's headings, or be said to
/// be the CSV's ("the CSV's paper_peak_hz column") or a CSV file's name, since the page's headings
/// read differently.
void check_CaptionsNameOnlyColumnsTheTableShows(const std::string& html) {
  const std::regex figure("<figure class=\"table\"[^>]*>([\\s\\S]*?)</figure>");
  const std::regex heading("<th[^>]*>([^<]*)</th>");
  const std::regex text("<(caption|figcaption)[^>]*>([\\s\\S]*?)</(caption|figcaption)>");
  const std::regex column("\\*?\\b[a-z][a-z0-9]*(_[a-z0-9]+)+\\b");
  size_t tables = 0;
  for (std::sregex_iterator f(html.begin(), html.end(), figure), end; f != end; ++f) {
    ++tables;
    const std::string t = (*f)[1];
    std::set<std::string> headings;
    for (std::sregex_iterator h(t.begin(), t.end(), heading); h != end; ++h) headings.insert((*h)[1]);
    for (std::sregex_iterator c(t.begin(), t.end(), text); c != end; ++c) {
      const std::string words = std::regex_replace(std::string((*c)[2]), std::regex("<[^>]+>"), " ");
      for (std::sregex_iterator w(words.begin(), words.end(), column); w != end; ++w) {
        const std::string name = w->str();
        const std::string before = words.substr(0, static_cast<size_t>(w->position()));
        const bool csv =
            before.size() >= 6 && before.rfind("CSV") != std::string::npos && before.size() - before.rfind("CSV") <= 8;
        const bool file = words.compare(static_cast<size_t>(w->position() + w->length()), 4, ".csv") == 0;
        EXPECT_TRUE(headings.count(name) > 0 || csv || file) << "'" << name << "' in: " << words;
      }
    }
  }
  EXPECT_GE(tables, 8u);
}

void check_ReportIsSelfContainedAndReferencesEveryFigure(const fs::path* out_,
                                                         const isd::report::ReproduceResult* result_) {
  (void)result_;
  const std::string html = slurp(*out_ / "report.html");
  // Five summary lines above the findings; Tables 4 and 5 laid out by output and design.
  const size_t summary = html.find("<h2 id=\"summary\">"), findings = html.find("<h2 id=\"findings\">");
  ASSERT_NE(summary, std::string::npos);
  ASSERT_LT(summary, findings);
  const std::string lines = html.substr(summary, findings - summary);
  size_t items = 0;
  for (size_t p = lines.find("<li>"); p != std::string::npos; p = lines.find("<li>", p + 4)) ++items;
  EXPECT_EQ(items, 5u);
  EXPECT_NE(lines.find("s = 0.5"), std::string::npos) << lines;
  EXPECT_NE(html.find("<th colspan=\"3\">linear ISD</th>"), std::string::npos);
  EXPECT_EQ(html.find("contract"), std::string::npos) << "internal wording in the page";
  std::set<std::string> pngs;
  for (const auto& e : fs::directory_iterator(*out_ / "figures"))
    if (e.path().extension() == ".png") pngs.insert(e.path().stem().string());
  EXPECT_GE(pngs.size(), 18u);
  for (const auto& name : pngs) {
    EXPECT_NE(html.find("figures/" + name + ".png"), std::string::npos) << name;
    EXPECT_NE(html.find("id=\"" + name + "\""), std::string::npos) << name;
  }
  // Figures are embedded, not linked: one data: PNG per figure, and no external stylesheet or script.
  size_t embedded = 0;
  for (size_t at = html.find("src=\"data:image/png;base64,"); at != std::string::npos;
       at = html.find("src=\"data:image/png;base64,", at + 1))
    ++embedded;
  EXPECT_EQ(embedded, pngs.size());
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  check_CaptionsNameOnlyColumnsTheTableShows(html);
  for (const char* section : {"Findings", "Table 3", "Table 4", "Table 5", "Calibration"})
    EXPECT_NE(html.find(section), std::string::npos) << section;
}

// summary.json's dominated_by_front flags against the front in tables/pareto.csv (RMS printed to
// 5 significant digits, hence the 1e-4 margins): a flagged design has a front point at least as
// good in all three outputs, an unflagged one has none clearly better in all three.
void check_DominanceFlagsAgreeWithTheFront(const fs::path* out_, const isd::report::ReproduceResult* result_) {
  (void)result_;
  const auto j = nlohmann::json::parse(slurp(*out_ / "summary.json"));
  std::ifstream csv(*out_ / "tables" / "pareto.csv");
  std::string line;
  std::getline(csv, line);
  ASSERT_EQ(line, "layout,k1,b,c,BA,SWS,DTL,J");
  std::map<std::string, std::vector<std::array<double, 3>>> front;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    ASSERT_EQ(f.size(), 8u) << line;
    front[f[0]].push_back({std::stod(f[4]), std::stod(f[5]), std::stod(f[6])});
  }
  for (const char* layout : {"parallel", "series"}) {
    const auto& L = j.at("layouts").at(layout);
    const auto& flags = L.at("dominated_by_front");
    ASSERT_EQ(flags.size(), L.at("designs").size());
    ASSERT_FALSE(front[layout].empty()) << layout;
    for (size_t i = 0; i < flags.size(); ++i) {
      const auto& rms = L.at("designs")[i].at("rms_covariance");
      const std::array<double, 3> d{rms.at("BA").get<double>(), rms.at("SWS").get<double>(),
                                    rms.at("DTL").get<double>()};
      auto all_within = [&](double factor) {
        for (const auto& p : front[layout])
          if (p[0] <= d[0] * factor && p[1] <= d[1] * factor && p[2] <= d[2] * factor) return true;
        return false;
      };
      if (flags[i].get<bool>())
        EXPECT_TRUE(all_within(1 + 1e-4)) << layout << " design " << i << " is flagged dominated";
      else
        EXPECT_FALSE(all_within(1 - 1e-4)) << layout << " design " << i << " is flagged not dominated";
    }
  }
}

class QuickRun : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    out_ = new fs::path(scratch("quick"));
    result_ = new isd::report::ReproduceResult(isd::report::run_reproduce(quick_options(*out_)));
  }
  static void TearDownTestSuite() {
    fs::remove_all(out_->parent_path());
    delete out_;
    delete result_;
  }
  static fs::path* out_;
  static isd::report::ReproduceResult* result_;
};
fs::path* QuickRun::out_ = nullptr;
isd::report::ReproduceResult* QuickRun::result_ = nullptr;

// One quick run is shared by the checks below (each ctest entry is its own process, and a run
// costs seconds of gnuplot): every file, the tables' columns, summary.json, the page.
TEST_F(QuickRun, WritesEveryFileWithTheExpectedContent) {
  {
    SCOPED_TRACE("WritesEveryTopLevelFileAndNoTemporaryDirectory");
    check_WritesEveryTopLevelFileAndNoTemporaryDirectory(out_, result_);
  }
  {
    SCOPED_TRACE("TablesHaveTheExpectedColumns");
    check_TablesHaveTheExpectedColumns(out_, result_);
  }
  {
    SCOPED_TRACE("SummaryParsesAndRecordsSettingsAndVersions");
    check_SummaryParsesAndRecordsSettingsAndVersions(out_, result_);
  }
  {
    SCOPED_TRACE("ReportIsSelfContainedAndReferencesEveryFigure");
    check_ReportIsSelfContainedAndReferencesEveryFigure(out_, result_);
  }
  {
    SCOPED_TRACE("DominanceFlagsAgreeWithTheFront");
    check_DominanceFlagsAgreeWithTheFront(out_, result_);
  }
}

TEST_F(QuickRun, SameSeedGivesTheSameTables) {
  const fs::path again = scratch("again");
  isd::report::run_reproduce(quick_options(again));
  for (const char* t : {"table3_designs", "table4_parallel", "table5_series", "pareto", "eps_sweep"})
    EXPECT_EQ(slurp(*out_ / "tables" / (std::string(t) + ".csv")), slurp(again / "tables" / (std::string(t) + ".csv")))
        << t;
  fs::remove_all(again);
}

TEST(Reproduce, MissingGnuplotFailsBeforeWritingAnything) {
  const fs::path out = scratch("no-gnuplot");
  auto o = quick_options(out);
  o.gnuplot = "/nonexistent/gnuplot-for-isd-test";
  EXPECT_THROW(isd::report::run_reproduce(o), isd::report::ReproduceError);
  EXPECT_FALSE(fs::exists(out));
  std::ostringstream log;
  o.log = &log;
  EXPECT_EQ(isd::report::reproduce(o), 1);
  EXPECT_NE(log.str().find("gnuplot"), std::string::npos) << log.str();
  EXPECT_FALSE(fs::exists(out));
  fs::remove_all(out.parent_path());
}

TEST(Reproduce, BadOptionsAreUsageErrors) {
  auto o = quick_options(scratch("bad"));
  o.speed_m_per_s = -3.0;
  std::ostringstream log;
  o.log = &log;
  EXPECT_EQ(isd::report::reproduce(o), 2);
  o.speed_m_per_s.reset();
  o.road_class = 'Z';
  EXPECT_EQ(isd::report::reproduce(o), 2);
  EXPECT_FALSE(fs::exists(o.out_dir));
  fs::remove_all(fs::path(o.out_dir).parent_path());
}

}  // namespace
