// Opens a quick run's report.html in headless Chromium and reads the status the page's own inline
// script writes on <html> after `load`: no script errors, every <img> decoded (naturalWidth > 0).
// Skips (with a message) only when /usr/bin/chromium is not installed.
#include "isd/report/reproduce.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>

namespace fs = std::filesystem;

namespace {

const char* kChromium = "/usr/bin/chromium";

std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  ::pclose(p);
  return out;
}

std::string attr(const std::string& dom, const std::string& name) {
  // Only the <html> start tag: the DOM holds megabytes of base64 images.
  const size_t at = dom.find("<html");
  if (at == std::string::npos) return "(no <html>)";
  const std::string tag = dom.substr(at, dom.find('>', at) - at + 1);
  std::smatch m;
  const std::regex re("\\s" + name + "=\"([^\"]*)\"");
  return std::regex_search(tag, m, re) ? m[1].str() : std::string("(missing)");
}

TEST(ReportBrowser, PageLoadsWithoutScriptErrorsAndEveryImageDecodes) {
  if (!fs::exists(kChromium))
    GTEST_SKIP() << kChromium << " is not installed (.ci/run installs it); browser check skipped";
  const fs::path base = fs::temp_directory_path() / ("isd-report-browser-" + std::to_string(::getpid()));
  fs::remove_all(base);
  isd::report::ReproduceOptions o;
  o.out_dir = (base / "out").string();
  o.seed = 3;
  o.quick = true;
  o.threads = 2;
  const auto r = isd::report::run_reproduce(o);

  const std::string cmd = std::string(kChromium) +
                          " --headless --no-sandbox --disable-gpu --disable-background-networking "
                          "--disable-component-update --disable-sync --no-first-run --user-data-dir=" +
                          (base / "profile").string() + " --virtual-time-budget=10000 --dump-dom 'file://" +
                          r.report_html + "' 2>/dev/null";
  const std::string dom = run(cmd);
  ASSERT_NE(dom.find("<html"), std::string::npos) << "chromium printed no DOM";
  EXPECT_EQ(attr(dom, "data-status"), "ok");
  EXPECT_EQ(attr(dom, "data-js-errors"), "0");
  EXPECT_EQ(attr(dom, "data-broken-images"), "0");
  EXPECT_EQ(attr(dom, "data-images"), std::to_string(r.n_figures));
  fs::remove_all(base);
}

}  // namespace
