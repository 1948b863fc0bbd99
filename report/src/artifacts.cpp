// Tables, figures and the small amount of process plumbing the report needs.
#include "artifacts.h"

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace isd::report::detail {

std::string fmt(double v, int sig) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream os;
  const double a = std::fabs(v);
  // Fixed notation in the range engineers read at a glance, scientific outside it.
  if (a != 0.0 && (a < 1e-3 || a >= 1e7)) {
    os << std::setprecision(sig - 1) << std::scientific << v;
  } else {
    const int digits_before = a >= 1.0 ? static_cast<int>(std::floor(std::log10(a))) + 1 : 0;
    int decimals = std::max(0, sig - digits_before);
    if (a != 0.0 && a < 1.0) decimals = sig - 1 - static_cast<int>(std::floor(std::log10(a)));
    os << std::fixed << std::setprecision(decimals) << v;
  }
  return os.str();
}

std::string pct(double v) {
  if (!std::isfinite(v)) return fmt(v);
  std::ostringstream os;
  os << std::fixed << std::setprecision(2) << v;
  return os.str();
}

static std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

void write_csv(const Table& t, const fs::path& file) {
  std::ofstream os(file);
  if (!os) throw std::runtime_error("cannot write " + file.string());
  for (size_t i = 0; i < t.columns.size(); ++i) os << (i ? "," : "") << csv_field(t.columns[i]);
  os << "\n";
  for (const auto& row : t.rows) {
    for (size_t i = 0; i < row.size(); ++i) os << (i ? "," : "") << csv_field(row[i]);
    os << "\n";
  }
  if (!os) throw std::runtime_error("error writing " + file.string());
}

std::string html_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char ch : s) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

std::string table_html(const Table& t) {
  std::ostringstream os;
  os << "<figure class=\"table\" id=\"" << t.name << "\"><table>\n<caption>" << html_escape(t.title)
     << " <a class=\"csv\" href=\"tables/" << t.name << ".csv\">(CSV)</a></caption>\n<thead><tr>";
  for (const auto& c : t.columns) os << "<th>" << html_escape(c) << "</th>";
  os << "</tr></thead>\n<tbody>\n";
  for (const auto& row : t.rows) {
    os << "<tr>";
    for (size_t i = 0; i < row.size(); ++i)
      os << (i == 0 ? "<th>" : "<td>") << html_escape(row[i]) << (i == 0 ? "</th>" : "</td>");
    os << "</tr>\n";
  }
  os << "</tbody></table>\n";
  if (!t.note.empty()) os << "<figcaption>" << html_escape(t.note) << "</figcaption>";
  os << "</figure>\n";
  return os.str();
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char ch : s) {
    if (ch == '\'')
      out += "'\\''";
    else
      out += ch;
  }
  return out + "'";
}

int run_capture(const std::string& command, std::string& output) {
  output.clear();
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return -1;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) output.append(buf.data(), n);
  const int status = ::pclose(pipe);
  if (status == -1) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

// gnuplot string literal in single quotes (only ' needs doubling).
std::string gp_literal(const std::string& name) {
  std::string out;
  for (char ch : name) {
    if (ch == '_' || ch == '^' || ch == '@' || ch == '&' || ch == '~' || ch == '{' || ch == '}') out += '\\';
    out += ch;
  }
  return out;
}

static std::string gp_str(const std::string& s) {
  std::string out = "'";
  for (char ch : s) {
    if (ch == '\'')
      out += "''";
    else
      out += ch;
  }
  return out + "'";
}

static void write_body(std::ostream& os, const Figure& fig) {
  const bool multi = fig.panels.size() > 1;
  if (multi)
    os << "set multiplot layout " << (fig.stacked ? fig.panels.size() : 1) << ','
       << (fig.stacked ? 1 : fig.panels.size()) << "\n";
  for (const auto& p : fig.panels) {
    os << "reset\n"
          "set border lw 1.2\nset grid lt 1 lc rgb '#e4e4e4' lw 1\nset key top right box opaque\n"
          "set tics nomirror\nset border 3\n";
    os << "set title " << gp_str(p.title) << "\n";
    os << "set xlabel " << gp_str(p.xlabel) << "\nset ylabel " << gp_str(p.ylabel) << "\n";
    if (p.logx) os << "set logscale x\nset format x '10^{%T}'\nset mxtics 10\n";
    if (p.logy) os << "set logscale y\nset format y '10^{%T}'\n";
    for (const auto& e : p.extra) os << e << "\n";
    os << "plot ";
    for (size_t i = 0; i < p.series.size(); ++i) {
      const auto& s = p.series[i];
      os << (i ? ", \\\n     " : "") << gp_str(fig.name + ".dat") << " index " << s.block << " using " << s.using_spec
         << " with " << s.style << " " << (s.title.empty() ? std::string("notitle") : "title " + gp_str(s.title));
    }
    os << "\n";
  }
  if (multi) os << "unset multiplot\n";
}

void write_figure_sources(const Figure& fig, const fs::path& figures_dir) {
  const fs::path src = figures_dir / "src";
  fs::create_directories(src);
  {
    std::ofstream os(src / (fig.name + ".dat"));
    if (!os) throw std::runtime_error("cannot write " + (src / (fig.name + ".dat")).string());
    os << std::setprecision(10);
    for (size_t b = 0; b < fig.blocks.size(); ++b) {
      if (b) os << "\n\n";
      os << "# block " << b << "\n";
      for (const auto& row : fig.blocks[b]) {
        for (size_t i = 0; i < row.size(); ++i) os << (i ? " " : "") << row[i];
        os << "\n";
      }
      // gnuplot refuses to plot an empty block ("no data"); a NaN row keeps the index valid.
      if (fig.blocks[b].empty()) os << "NaN NaN NaN\n";
    }
  }
  std::ofstream gp(src / (fig.name + ".gp"));
  if (!gp) throw std::runtime_error("cannot write " + (src / (fig.name + ".gp")).string());
  gp << "# " << fig.caption << "\n# Generated by isd reproduce; run from this folder: gnuplot " << fig.name << ".gp\n";
  gp << "set encoding utf8\n";
  gp << "set terminal pngcairo size " << fig.width << "," << fig.height
     << " enhanced font 'DejaVu Sans,11' linewidth 1.3\nset output '../" << fig.name << ".png'\n";
  write_body(gp, fig);
  gp << "unset output\n";
  gp << "set terminal svg size " << fig.width << "," << fig.height
     << " enhanced font 'DejaVu Sans,11' linewidth 1.3 background rgb 'white'\nset output '../" << fig.name
     << ".svg'\n";
  write_body(gp, fig);
  gp << "unset output\n";
}

void draw_figures(const std::vector<Figure>& figs, const fs::path& figures_dir, const std::string& gnuplot,
                  int threads) {
  const fs::path src = figures_dir / "src";
  std::atomic<size_t> next{0};
  std::mutex mu;
  std::string first_error;
  auto worker = [&] {
    for (size_t i = next++; i < figs.size(); i = next++) {
      const auto& f = figs[i];
      std::string out;
      const int rc = run_capture(
          "cd " + shell_quote(src.string()) + " && " + shell_quote(gnuplot) + " " + shell_quote(f.name + ".gp"), out);
      std::string err;
      if (rc != 0) err = "gnuplot failed on figure " + f.name + " (exit " + std::to_string(rc) + "): " + out;
      for (const char* ext : {".png", ".svg"}) {
        const fs::path img = figures_dir / (f.name + ext);
        std::error_code ec;
        if (err.empty() && (!fs::exists(img, ec) || fs::file_size(img, ec) == 0))
          err = "gnuplot left no image " + img.string() + ": " + out;
      }
      if (!err.empty()) {
        std::lock_guard<std::mutex> lock(mu);
        if (first_error.empty()) first_error = err;
      }
    }
  };
  const int n = std::max(1, std::min<int>(threads, static_cast<int>(figs.size())));
  std::vector<std::thread> pool;
  for (int t = 0; t < n; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (!first_error.empty()) throw std::runtime_error(first_error);
}

std::string base64_file(const fs::path& file) {
  std::ifstream is(file, std::ios::binary);
  if (!is) throw std::runtime_error("cannot read " + file.string());
  const std::string bytes((std::istreambuf_iterator<char>(is)), std::istreambuf_iterator<char>());
  static const char* tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += tbl[(v >> 18) & 63];
    out += tbl[(v >> 12) & 63];
    out += tbl[(v >> 6) & 63];
    out += tbl[v & 63];
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += tbl[(v >> 18) & 63];
    out += tbl[(v >> 12) & 63];
    out += (i + 1 < bytes.size()) ? tbl[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

}  // namespace isd::report::detail
