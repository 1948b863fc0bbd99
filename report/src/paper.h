// Internal to isd_report: the numbers the seed paper prints (Feng et al., Machines 2025, 13, 1011),
// typed in once so every comparison in the report reads them from one place.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace isd::report::detail::paper {

/// Outputs in the order every table uses.
inline const std::array<const char*, 3> kOutputs{"BA", "SWS", "DTL"};
inline const std::array<const char*, 3> kUnits{"m/s²", "m", "N"};
inline const std::array<const char*, 3> kLongNames{"body acceleration", "suspension working space",
                                                   "dynamic tyre load"};

/// Passive RMS (Section 3.1).
inline const std::array<double, 3> kPassiveRms{1.1868, 0.0105, 888.0};

struct PaperDesign {
  std::string layout;  ///< "parallel" | "series"
  std::string spring;  ///< "linear" | "nonlinear"
  double k1, b, c, eps, k3;
  std::array<double, 3> rms;           ///< Tables 4 and 5
  std::array<double, 3> decrease_pct;  ///< Tables 4 and 5, as printed
};

/// Table 3 designs with their Table 4/5 RMS values.
inline const std::vector<PaperDesign> kDesigns{
    {"parallel", "linear", 13005, 2.75, 1240, 0, 0, {1.1163, 0.0094, 880}, {5.94, 10.48, 0.9}},
    {"parallel", "nonlinear", 11592, 1.01, 1204, 0.18, 81, {1.0921, 0.0096, 873}, {7.98, 8.57, 1.69}},
    {"series", "linear", 17706, 298.64, 1297, 0, 0, {1.1360, 0.0098, 842}, {4.28, 6.67, 5.18}},
    {"series", "nonlinear", 18965, 270.27, 1351, 0.07, 26, {1.1568, 0.0097, 831}, {2.53, 7.62, 6.42}},
};

/// Resonance frequencies (Hz) the paper lists for its nonlinear designs (Section 4.3), per output.
struct PaperPeaks {
  std::string layout;
  std::array<std::array<double, 2>, 3> f_hz;  ///< [output][low, high]
};
inline const std::vector<PaperPeaks> kPeaks{
    {"parallel", {{{1.11, 10.31}, {1.11, 10.01}, {1.11, 10.91}}}},
    {"series", {{{1.11, 10.51}, {1.11, 10.01}, {1.01, 11.01}}}},
};

/// The paper's GA (Section 3.1).
inline constexpr int kGaPopulation = 60;
inline constexpr int kGaGenerations = 20;
inline constexpr double kGaCrossover = 0.8;
inline constexpr double kGaMutation = 0.2;

}  // namespace isd::report::detail::paper
