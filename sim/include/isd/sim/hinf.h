// isd/sim/hinf.h — the H∞ norm sup_ω |G(jω)| of the transfer from one input's quantity to each
// output, with the frequency of the peak (docs/hinf.md).
//
// The algorithm is guaranteed, not a frequency grid: the level-set iteration of Boyd–Balakrishnan
// and Bruinsma–Steinbuch on the Hamiltonian matrix of (A, b, c, d) at a level γ — whose imaginary-
// axis eigenvalues jω are exactly the frequencies where |G(jω)| = γ — started from a lower bound at
// the poles' frequencies, with the peak refined by safeguarded Newton steps on |G(jω)|² between the
// crossings. A value is returned only when the Hamiltonian at value·(1 + tolerance) has no
// imaginary-axis eigenvalue that |G| confirms: then the norm lies in [value, value·(1 + tolerance)].
// All functions are reentrant.
#pragma once

#include "isd/model.hpp"
#include "isd/sim/analysis.h"
#include "isd/sim/road.h"

#include <string>
#include <vector>

namespace isd::sim {

struct HinfOptions {
  double tolerance = 1e-9;  ///< relative accuracy certified: norm ∈ [value, value·(1 + tolerance)]
  int max_iterations = 60;  ///< level-set iterations (Hamiltonian eigenvalue solves) per output at most
  /// hinf_gradient with several peaks within 1e-2 of the norm: the weights w (one per wrt entry,
  /// default 1) of the step Δp_i = −w_i·c·g_i an optimiser will take along the returned direction g
  /// (a scaled-variable optimiser: w_i = (hi_i − lo_i)²). See HinfGradient::d_value.
  std::vector<double> metric;
};

/// The norm of one single-input single-output transfer G(s) = c (sI − A)⁻¹ b + d.
struct HinfSiso {
  bool ok = false;
  std::string why;       ///< when !ok: why the value could not be certified
  double value = 0.0;    ///< sup_ω |G(jω)|
  double omega = 0.0;    ///< the peak's angular frequency, rad/s (+inf when the supremum is |d| at ω → ∞)
  int eigen_solves = 0;  ///< Hamiltonian eigenvalue problems solved (size 2n)
  int evaluations = 0;   ///< complex frequency-response evaluations
};

/// The H∞ norm of (A, b, c, d): A n × n row-major, asymptotically stable (not checked here: the
/// model-level hinf() refuses marginal and unstable designs first). Exposed for tests and benchmarks.
HinfSiso hinf_siso(int n, const double* A, const double* b, const double* c, double d, const HinfOptions& options = {});

/// Every peak of |G(jω)| within `relative` of the norm h (local maxima with |G| ≥ h·(1 − relative)),
/// from the Hamiltonian at that level and Newton refinement in each interval; angular frequencies.
std::vector<double> hinf_active_peaks(int n, const double* A, const double* b, const double* c, double d, double h,
                                      double relative, int* eigen_solves = nullptr);

struct HinfResult {
  Status status = Status::Ok;
  std::string message;  ///< why, when status != Ok
  /// Short name of a refusal: "unstable" (an eigenvalue with Re ≥ −1e-10·max(1, |λ|max), the
  /// frequency responses' test), "delayed-roads" (a track whose roads have different delays: the
  /// transfer is not rational), "not-certified" (the level-set iteration did not certify a value).
  std::string reason;
  std::string from;                  ///< the input's name: its track or force name, "road" for a one-road model
  bool linearised = false;           ///< the network is nonlinear: these are the norms of its linearisation at 0
  std::vector<double> value;         ///< per output; +inf when the output depends on a derivative of the road directly
  std::vector<double> frequency_hz;  ///< per output; the peak's frequency (0: static; +inf: at ω → ∞)
  std::vector<int> active_peaks;     ///< filled by hinf_gradient: peaks within 1e-2 of the norm (1: exact derivative)
  std::vector<std::string> notes;    ///< e.g. why an output is +inf
  int eigen_solves = 0;              ///< Hamiltonian eigenvalue problems over all outputs
  bool ok() const { return status == Status::Ok; }
};

/// The input channels hinf accepts for a model of several inputs: its tracks (a road profile's
/// displacement), then its forces (N); empty for a one-road model (its road is the only input).
std::vector<std::string> hinf_input_names(const Model& model);

/// The H∞ norm of every output's transfer from input `input` (an index into hinf_input_names; −1:
/// the only input, which a one-road model and a model with one channel have). A track's quantity is
/// its profile's displacement; `road` gives the vehicle speed for the delays of a track's roads,
/// which must all be equal for the transfer to be rational (else reason "delayed-roads").
/// Throws std::invalid_argument for a wrong parameter count or an input out of range (or −1 with
/// several channels).
HinfResult hinf(const Model& model, const std::vector<double>& p, int input = -1, const RoadSpec& road = {},
                const HinfOptions& options = {});

struct HinfGradient {
  HinfResult value;  ///< what hinf returns, plus active_peaks
  /// ∂value_o/∂p_wrt[w] at d_value[o·wrt.size() + w]: Danskin's derivative at the peak ω*,
  /// ∂|G(jω*)|/∂p = Re(conj(G) ∂G/∂p)/|G| with ∂G from the model's linear_p — exact while one peak
  /// is within 1e-2 of the norm. With several such peaks (the norm has a kink where they are equal)
  /// the value is a descent direction instead: the combination Σλ_i g_i of their gradients of a
  /// proximal bundle step (docs/hinf.md) — the highest peak's gradient at the band's edge, the
  /// minimum-norm element of their hull where they are equal (0 at a minimax point), steering
  /// towards balance in between. NaN where the value is 0 or infinite. Empty unless value.ok().
  std::vector<double> d_value;
  bool ok() const { return value.ok(); }
};
/// hinf and its derivatives by the parameters `wrt` (indices into p; empty: all). A model without
/// linear_p gives Status::Unsupported.
HinfGradient hinf_gradient(const Model& model, const std::vector<double>& p, int input = -1, const RoadSpec& road = {},
                           const std::vector<int>& wrt = {}, const HinfOptions& options = {});

}  // namespace isd::sim
