// isd/optim/calibrate.h — identify what the seed paper leaves unstated (docs/calibration.md).
//
// The paper prints neither the passive suspension's k1 and c nor an unambiguous road: its RMS tables
// are our only data. Unknowns θ = (passive_k1, passive_c, intensity_scale s, f0). Data: 15 RMS
// values (passive BA/SWS/DTL and the four Table 3 ISD designs of Tables 4 and 5). Residuals
//
//   e_i(θ) = model_i(θ)/paper_i − 1        (optionally divided by the printed precision δ_i/paper_i)
//
// are minimised over log θ, first globally with pagmo2 (sade) over the given ranges, then with Ceres.
// Standard errors come from the Jacobian at the estimate: Cov(log θ) ≈ σ²·(JᵀJ)⁻¹, σ² = Σe²/(m − 4),
// so the standard error of log θ_k is the relative standard error of θ_k.
#pragma once

#include "isd/model.hpp"
#include "isd/sim/analysis.h"
#include "isd/sim/road.h"

#include <map>
#include <string>
#include <vector>

namespace isd::optim {

/// One design whose published RMS values are data.
struct CalibrationCase {
  std::string label;  ///< e.g. "parallel linear"
  Model model;
  std::vector<double> params;     ///< full parameter vector (for the passive case k1, c are overwritten)
  bool is_passive = false;        ///< k1 and c come from the estimate θ
  std::vector<double> paper_rms;  ///< BA, SWS, DTL as printed
  std::vector<double> precision;  ///< half a unit of the last printed digit, same units (e.g. 0.5e-4 m)
};

/// The paper's 15 numbers at its Table 3 designs (m1 320, m2 45, k2 190000), on the given models
/// (the passive, parallel_isd and series_isd networks; parameters looked up by name).
std::vector<CalibrationCase> paper_calibration_cases(const Model& passive, const Model& parallel_isd,
                                                     const Model& series_isd);

struct CalibrationOptions {
  double k1_lo = 5e3, k1_hi = 3e4;  ///< N/m (log-uniform search)
  double c_lo = 300, c_hi = 4000;   ///< N s/m
  double s_lo = 0.1, s_hi = 4.0;    ///< intensity scale
  /// Hz. The upper end is 3 Hz, not 1 Hz: with 1 Hz the paper's data put f0 on the bound (see
  /// docs/calibration.md); the interior optimum is near 1.26 Hz.
  double f0_lo = 0.001, f0_hi = 3.0;
  bool weight_by_precision = false;                    ///< divide each residual by its printed relative precision
  sim::RmsMethod method = sim::RmsMethod::Covariance;  ///< covariance is adequate (see docs)
  unsigned population = 40;
  unsigned generations = 60;
  unsigned seed = 1;
  unsigned threads = 0;
  double max_solver_time_s = 20.0;
  bool check_equivalent_linearization = true;  ///< re-evaluate the nonlinear designs with EqL at the estimate
};

struct CalibrationResidual {
  std::string quantity;  ///< e.g. "parallel linear SWS"
  double paper = 0.0;
  double model = 0.0;
  double relative = 0.0;            ///< model/paper − 1
  double precision_relative = 0.0;  ///< printed precision / paper
};

struct CalibrationResult {
  std::map<std::string, double> estimates;        ///< passive_k1, passive_c, intensity_scale, f0
  std::map<std::string, double> standard_errors;  ///< absolute, from the linearised covariance
  std::map<std::string, double> relative_standard_errors;
  std::vector<std::string> names;                ///< order of the correlation matrix
  std::vector<std::vector<double>> correlation;  ///< 4×4
  std::vector<CalibrationResidual> residuals;    ///< all 15
  double max_relative_residual = 0.0;            ///< max |relative|
  double rms_relative_residual = 0.0;
  std::vector<double> passive_rms;  ///< BA SWS DTL at the estimate
  double cost = 0.0;                ///< ½Σe² at the estimate (weighted if so chosen)
  std::uint64_t evaluations = 0;
  std::string termination;                   ///< Ceres
  double eql_max_relative_difference = 0.0;  ///< |EqL/covariance − 1| over nonlinear cases
  std::vector<std::string> notes;            ///< interpretation (e.g. s ≈ 0.5 → ISO 8608 convention)
};

/// Calibrate θ against `cases` on `base_road` (class, speed, g0, n0 taken from it; s and f0 are
/// estimated). Throws std::invalid_argument for bad ranges or cases, std::runtime_error if no
/// admissible θ is found.
CalibrationResult calibrate(const std::vector<CalibrationCase>& cases, const sim::RoadSpec& base_road,
                            const CalibrationOptions& options = {});

/// The residuals (model/paper − 1) at a given θ, in case order (BA, SWS, DTL each). Non-finite
/// entries mean the model could not be evaluated there.
std::vector<CalibrationResidual> calibration_residuals(const std::vector<CalibrationCase>& cases,
                                                       const sim::RoadSpec& base_road, double passive_k1,
                                                       double passive_c, double intensity_scale, double f0_hz,
                                                       sim::RmsMethod method = sim::RmsMethod::Covariance);

}  // namespace isd::optim
