// isd/sim/freq.h — frequency responses: amplitude of each output per unit road-displacement amplitude.
#pragma once

#include "isd/model.hpp"
#include "isd/sim/analysis.h"

#include <complex>
#include <string>
#include <vector>

namespace isd::sim {

enum class FreqMethod {
  Linear,           ///< |C (jωI − A)⁻¹ B(jω) + D(jω)| of the linearisation
  HarmonicBalance,  ///< single-harmonic balance of the nonlinear model at road amplitude A
  SineDwell         ///< steady-state first harmonic from RK4 simulation of q = A sin ωt
};
/// "linear", "harmonic-balance", "sine-dwell"; throws std::invalid_argument otherwise.
FreqMethod parse_freq_method(const std::string& name);
const char* to_string(FreqMethod m);

struct FreqOptions {
  double amplitude_m = 0.01;   ///< road displacement amplitude (nonlinear methods)
  int dwell_settle_periods = 0;  ///< 0: chosen from the slowest pole
  int dwell_measure_periods = 10;
  int steps_per_period = 400;
  int harmonic_samples = 64;   ///< time samples per period in harmonic balance
};

struct FreqResult {
  Status status = Status::Ok;
  std::string message;
  FreqMethod method = FreqMethod::Linear;
  std::vector<double> frequency_hz;
  std::vector<std::vector<double>> magnitude;  ///< magnitude[output][i]
  bool ok() const { return status == Status::Ok; }
};

/// n log-spaced frequencies from f1 to f2 (inclusive); throws std::invalid_argument if not 0 < f1 < f2, n ≥ 2.
std::vector<double> log_space(double f1, double f2, int n);

FreqResult freq_response(const Model& model, const std::vector<double>& p, const std::vector<double>& f_hz,
                         FreqMethod method, const FreqOptions& options = {});

/// Complex linear response H_k(j2πf) of every output per unit road displacement.
std::vector<std::vector<std::complex<double>>> linear_response(const Model& model, const std::vector<double>& p,
                                                               const std::vector<double>& f_hz);

struct Peak {
  double frequency_hz;
  double magnitude;
};
/// Local maxima of a sampled magnitude curve, refined by a parabola through the three samples around each.
std::vector<Peak> find_peaks(const std::vector<double>& f_hz, const std::vector<double>& magnitude);

}  // namespace isd::sim
