// Private to isd_sim: the road of the H2 literature, f0 = 0 (docs/road.md, "The white-velocity
// road"). The road velocity q̇ = g w is white and q is a random walk, so the augmented system
// z = [x; q] of the filtered road has an eigenvalue at 0 and no stationary covariance. Instead the
// state is measured from the static response to the current road height:
//
//   x_ss(q) = −A⁻¹B₀ q,   ξ = x − x_ss(q) = x + v q,   v = A⁻¹B₀,
//   ξ̇ = A x + B₀ q + B₁ q̇ + v q̇ = A ξ + (B₁ + v) q̇ = A ξ + g (B₁ + v) w,
//   y  = C x + D₀ q + D₁ q̇ = C ξ + (D₀ − C v) q + D₁ q̇.
//
// ξ is stationary when A is Hurwitz. An output is stationary iff its static gain from q,
// s_o = D₀ − C_o v, is zero (to a relative tolerance): a constant road height then moves the whole
// car with it. Any other output (an absolute displacement) follows the road's random walk and is
// refused by name. q̈ (input order 2) stays refused as for every white-noise road.
//
// The covariance code keeps its layout m = n + 1 by appending a dummy state with ż = −z and no noise
// (covariance 0): A_w = [A, 0; 0, −1], b_w = [g (B₁ + v); 0], C_w = [C, s]. The equivalent
// linearisation therefore samples its Jacobians at q = 0 and x = ξ, exact when the nonlinear forces
// depend only on quantities of zero static gain (deflections).
#pragma once

#include "analysis_internal.hpp"
#include "lyapunov.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <string>
#include <vector>

namespace isd::sim::detail {

/// Relative tolerance on an output's static gain from q below which it counts as stationary: loose
/// enough for the roundoff of A⁻¹B₀ when A is ill-conditioned (cond(A)·eps up to ~1e-6), while a
/// genuinely non-stationary output (an absolute displacement) has a relative gain of order 1.
constexpr double kStaticGainTolerance = 1e-6;

/// The first output of the linearisation (A, B, C, D) whose static gain from q is not zero (−1 when
/// none), and v = A⁻¹B₀. False when A is singular (no static response: not asymptotically stable).
bool static_response(int n, int ny, const double* A, const double* B, const double* C, const double* D,
                     std::vector<double>& v, int& first_nonstationary);

/// The refusal of output o under f0 = 0 (Status::Unsupported).
RmsResult nonstationary_output(const Model& model, RmsMethod method, int o);

/// For the simulation: false (with `out` the refusal) when some output is not stationary under the
/// white road velocity, or the linearisation at p has no static response. Call after prepare().
bool white_velocity_outputs_stationary(const Model& model, const double* p, const double* cache, RmsMethod method,
                                       RmsResult& out);

/// rms_covariance and rms_covariance_gradient under f0 = 0 (cache already prepared).
RmsResult white_velocity_covariance(const Model& model, const double* p, const double* cache, const RoadSpec& road);
RmsGradient white_velocity_covariance_gradient(const Model& model, const double* p, const double* cache,
                                               const RoadSpec& road, const std::vector<int>& wrt);

template <int MaxN>
struct WhiteVelocity : LA<MaxN> {
  using typename LA<MaxN>::Aug;

  /// The system of the header comment in `out`; false with `r` the failure when A is singular or an
  /// output is not stationary.
  static bool augment(const Model& model, const double* A, const double* B, const double* C, const double* D, double g,
                      RmsMethod method, Aug& out, RmsResult& r) {
    const int n = model.n_states(), ny = model.n_outputs(), m = n + 1;
    std::vector<double> v;
    int bad = -1;
    if (!static_response(n, ny, A, B, C, D, v, bad)) {
      typename LA<MaxN>::Mat Am(n, n);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) Am(i, j) = A[i * n + j];
      r = failure(method, Status::Unstable,
                  "the linearisation of '" + model.name() + "' is not asymptotically stable: eigenvalue " +
                      format_complex(LA<MaxN>::rightmost_eigenvalue(Am)) +
                      " (it has no static response to a constant road height)");
      return false;
    }
    if (bad >= 0) {
      r = nonstationary_output(model, method, bad);
      return false;
    }
    const bool rate = model->input_order >= 1;
    out.A.setZero(m, m);
    out.b.setZero(m);
    out.C.setZero(ny, m);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) out.A(i, j) = A[i * n + j];
      out.b(i) = g * ((rate ? B[i * 3 + 1] : 0.0) + v[static_cast<size_t>(i)]);
    }
    out.A(n, n) = -1.0;  // the dummy state: decoupled, no noise, covariance 0
    for (int o = 0; o < ny; ++o) {
      double s = D[o * 3 + 0];
      for (int j = 0; j < n; ++j) {
        out.C(o, j) = C[o * n + j];
        s -= C[o * n + j] * v[static_cast<size_t>(j)];
      }
      out.C(o, n) = s;  // ~0 (checked); it multiplies the dummy state, whose variance is 0
    }
    return true;
  }
};

/// The augmented system of either road: the filtered one (LA::augment) or, for f0 = 0, the
/// white-velocity one above. False with `r` the failure (only for f0 = 0).
template <int MaxN>
bool augment_road(const Model& model, const double* A, const double* B, const double* C, const double* D,
                  const RoadSpec& road, RmsMethod method, typename LA<MaxN>::Aug& aug, RmsResult& r) {
  if (road.white_velocity()) return WhiteVelocity<MaxN>::augment(model, A, B, C, D, road.gain(), method, aug, r);
  LA<MaxN>::augment(model.n_states(), model.n_outputs(), A, B, C, D, road.pole(), road.gain(), model->input_order, aug);
  return true;
}

}  // namespace isd::sim::detail
