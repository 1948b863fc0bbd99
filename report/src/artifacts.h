// Internal to isd_report: tables (CSV + HTML), figures (gnuplot scripts + data → PNG and SVG), and
// the run directory that is renamed into place only when everything succeeded.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace isd::report::detail {

namespace fs = std::filesystem;

/// `v` with `sig` significant digits ("nan"/"inf" spelled out); used for every printed number so
/// the CSV and the HTML show the same digits.
std::string fmt(double v, int sig = 5);
/// Percentage with two decimals, e.g. "5.94".
std::string pct(double v);

/// A table of the report: the same content goes to tables/<name>.csv and into the page.
struct Table {
  std::string name;   ///< file stem, e.g. "table4_parallel"
  std::string title;  ///< caption in the page
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  std::string note;  ///< sentence under the table (how the numbers were computed)
};
/// RFC 4180 CSV: header row then rows; fields with a comma, quote or newline are quoted.
void write_csv(const Table& t, const fs::path& file);
std::string table_html(const Table& t);
std::string html_escape(const std::string& s);
/// A name written into a figure's text as it is: gnuplot's enhanced text would read `_` and `^` in a
/// user's output name (`seat_acc`) as a subscript and a superscript; this escapes its markup characters.
std::string gp_literal(const std::string& name);

/// One curve of a panel: a gnuplot `plot` element over one data block of the figure.
struct Series {
  int block = 0;                ///< index of the data block (gnuplot `index`)
  std::string using_spec;       ///< e.g. "1:2"
  std::string title;            ///< legend entry ("" = notitle)
  std::string style = "lines";  ///< gnuplot `with …` clause, e.g. "lines lw 2 lc rgb '#1f77b4'"
};

struct Panel {
  std::string title, xlabel, ylabel;
  bool logx = false, logy = false;
  std::vector<Series> series;
  std::vector<std::string> extra;  ///< gnuplot commands before `plot` (ranges, labels, arrows)
};

/// A figure: 1 or more panels side by side, written as figures/src/<name>.gp + <name>.dat and drawn
/// into figures/<name>.png and figures/<name>.svg.
struct Figure {
  std::string name;     ///< file stem, e.g. "fig03_BA_parallel"
  std::string caption;  ///< shown under the figure in the page
  int width = 900, height = 540;
  std::vector<Panel> panels;
  bool stacked = false;  ///< panels one above the other (default: side by side)
  /// Data blocks: each a list of rows of numbers; written separated by two blank lines.
  std::vector<std::vector<std::vector<double>>> blocks;
};

/// Write the data and script of `fig` into figures_dir/src/.
void write_figure_sources(const Figure& fig, const fs::path& figures_dir);
/// Run gnuplot on every figure's script (figures_dir/src/<name>.gp), up to `threads` at a time.
/// Throws std::runtime_error with gnuplot's message if one fails or leaves an empty image.
void draw_figures(const std::vector<Figure>& figs, const fs::path& figures_dir, const std::string& gnuplot,
                  int threads);

/// Run a shell command, capture its stdout+stderr; returns the exit status (-1 if it could not start).
int run_capture(const std::string& command, std::string& output);
/// Single-quote a string for /bin/sh.
std::string shell_quote(const std::string& s);

/// Base64 of a file's bytes (to embed PNGs in the page).
std::string base64_file(const fs::path& file);

}  // namespace isd::report::detail
