// Internal to isd_report: the state of one `isd report` run (network_report.h) and its steps.
#pragma once

#include "artifacts.h"

#include "isd/report/network_report.h"
#include "isd/sim/analysis.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace isd::report::detail {

inline const char* const kNetLine = "lines lw 1.6 lc rgb '#1f77b4'";
inline const char* const kNetPsd = "lines lw 1.6 lc rgb '#d62728'";
inline const char* const kNetRoad = "lines lw 1.2 lc rgb '#555555'";

struct NetReport {
  const NetworkReportInput& in;
  const NetworkReportOptions& o;
  fs::path dir;  ///< the temporary directory being filled
  std::vector<Table> tables;
  std::vector<Figure> figs;
  nlohmann::ordered_json data;           ///< summary.json, also embedded in the page
  sim::RmsResult cov;                    ///< the covariance RMS (net_rms)
  std::vector<std::vector<double>> psd;  ///< psd[output][i] on the frequency grid (net_frequency)
  std::string time_note;                 ///< why there are no time histories (net_time), if so
};

// The steps, in page order (network_report.cpp, network_page.cpp).
void net_model(NetReport& r);
void net_modes(NetReport& r);
void net_rms(NetReport& r);
void net_frequency(NetReport& r);
void net_hinf(NetReport& r);  // called by net_frequency: the exact H∞ norms beside the sampled peaks
void net_time(NetReport& r);
void net_optimum(NetReport& r);
/// Writes tables, figures (gnuplot), report.html and summary.json into r.dir.
void net_page(NetReport& r);

}  // namespace isd::report::detail
