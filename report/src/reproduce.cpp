// `isd reproduce`: the seed paper, step by step (docs/report.md explains every number).
//
// run_into is the sequence of steps (run.h declares them, step_*.cpp define them, one file per
// section of the page): models → calibration and road → passive baseline → the paper's designs
// and ours (GA + Ceres, NSGA-II) → Tables 3–5 → time histories → frequency responses → ε sweeps →
// Pareto fronts → findings → files → page → summary.json. Every sentence of the findings is
// formatted from numbers computed in this run. Between steps the run asks options.should_stop.
#include "isd/report/reproduce.h"

#include "artifacts.h"
#include "run.h"

#include "isd/sim/road.h"
#include "isd/support/files.h"

#include <unistd.h>

#include <iostream>

namespace isd::report {

namespace {

using namespace detail;

/// The run itself, writing into `dir` (the temporary directory).
ReproduceResult run_into(const ReproduceOptions& o, const fs::path& dir, const std::string& gnuplot_version,
                         const Logger& log) {
  Run run(o, dir, gnuplot_version, log);
  using Step = void (*)(Run&);
  static const Step kSteps[] = {step_load_models, step_calibration,    step_baseline,        step_designs,
                                step_tables,      step_time_histories, step_frequency,       step_eps_sweeps,
                                step_pareto,      step_findings,       step_write_artifacts, step_html};
  for (const Step step : kSteps) {
    step(run);
    if (o.should_stop && o.should_stop()) throw Interrupted();
  }
  return step_summary(run);
}

}  // namespace

std::string check_gnuplot(const std::string& gnuplot) {
  std::string out;
  const int rc = detail::run_capture(detail::shell_quote(gnuplot) + " --version", out);
  if (rc != 0)
    throw ReproduceError("gnuplot is needed to draw the figures but '" + gnuplot + "' could not be run (exit " +
                         std::to_string(rc) + "); install gnuplot (Debian: apt-get install gnuplot-nox)");
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  std::string terms;
  detail::run_capture(detail::shell_quote(gnuplot) + " -e " + detail::shell_quote("set terminal"), terms);
  for (const char* t : {"pngcairo", "svg"})
    if (terms.find(std::string(" ") + t + " ") == std::string::npos &&
        terms.find(std::string(" ") + t + "\n") == std::string::npos)
      throw ReproduceError(out + " has no '" + t +
                           "' terminal; install a gnuplot built with cairo (Debian: gnuplot-nox)");
  return out;
}

ReproduceResult run_reproduce(const ReproduceOptions& options) {
  if (options.out_dir.empty()) throw std::invalid_argument("reproduce: the output directory is empty");
  if (options.threads < 0) throw std::invalid_argument("reproduce: threads must be ≥ 0");
  {
    sim::RoadSpec r;  // validate the overrides before any work
    if (options.road_class) sim::road_class_g0(*options.road_class);
    if (options.speed_m_per_s) r.speed_m_per_s = *options.speed_m_per_s;
    if (options.g0_m3) r.g0_m3 = *options.g0_m3;
    if (options.f0_hz) r.f0_hz = *options.f0_hz;
    if (options.intensity_scale) r.intensity_scale = *options.intensity_scale;
    r.validate();
  }
  // Before any work: never replace a directory isd did not make (`--out .`, `--out ~`, a file).
  {
    fs::path out = fs::absolute(options.out_dir).lexically_normal();
    if (!out.has_filename()) out = out.parent_path();  // "dir/" and "." name the directory itself
    support::check_replaceable_dir(out);
  }
  Logger log{options};
  // Before anything is written: a run without gnuplot would end without figures.
  const std::string gp_version = check_gnuplot(options.gnuplot);
  log("using " + gp_version);

  // A fresh directory beside out_dir (mkdtemp, with the .isd-output marker), removed on failure and
  // swapped into place at the end: the old output survives until the new one is complete.
  support::OutputDir dir(options.out_dir);
  ReproduceResult r = run_into(options, dir.path(), gp_version, log);
  if (options.should_stop && options.should_stop()) throw Interrupted("interrupted");
  dir.commit();
  r.out_dir = dir.final_path().string();
  r.report_html = (dir.final_path() / "report.html").string();
  r.elapsed_s = log.elapsed();
  log("done in " + fmt(r.elapsed_s, 3) + " s: " + r.report_html);
  return r;
}

int reproduce(const ReproduceOptions& options) {
  auto say = [&](const std::string& msg) {
    if (options.progress) options.progress(msg);
    if (options.log != nullptr) *options.log << msg << "\n";
    if (!options.progress && options.log == nullptr) std::cerr << msg << "\n";
  };
  try {
    run_reproduce(options);
    return 0;
  } catch (const Interrupted&) {
    say("isd reproduce: interrupted; the previous output (if any) is unchanged");
    return 130;
  } catch (const std::invalid_argument& e) {
    say(std::string("isd reproduce: error: ") + e.what());
    return 2;
  } catch (const std::exception& e) {
    say(std::string("isd reproduce: error: ") + e.what());
    return 1;
  }
}

}  // namespace isd::report
