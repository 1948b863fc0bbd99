// isd/optim/refine_cost.h — the Ceres cost functions of optim::refine, exposed for tests and
// benchmarks (compare the exact Jacobian with central differences of the same residuals). Using
// them needs Ceres (the caller links Ceres::ceres); the rest of isd_optim does not expose it.
#pragma once

#include "isd/optim/optimize.h"

#include <cstdint>
#include <string>
#include <vector>

namespace ceres {
class CostFunction;
}

namespace isd::optim {

/// Whether refine() uses the exact Jacobian for this problem and these options (covariance method,
/// a model with linear_p, RefineOptions::exact_derivatives); otherwise
/// the reason in `why`.
bool refine_uses_exact_derivatives(const Scorer& scorer, const RefineOptions& options, std::string* why = nullptr);

/// The augmented-Lagrangian state of one inner solve (see refine.cpp): multipliers λ_k and scales s_k
/// of the constraints, penalty μ, the shift δ that makes the constraints met strictly, and f_ref.
struct RefineState {
  std::vector<double> lambda, scale;
  double mu = 10.0, shift = 0.0, f_ref = -1.0;
};
/// The state refine() starts with at x (λ = 0, scales from the sides of each constraint at x).
RefineState initial_refine_state(const Scorer& scorer, const std::vector<double>& x, const RefineOptions& options);

/// The refinement's residual block (r0 = √(2(f − f_ref)), r_k = max(0, λ_k + μ g_k)/√μ) over the normalised variables u
/// ∈ [0, 1]^n (one parameter block of n = variables.size()): the analytic cost function (`exact`, requires
/// refine_uses_exact_derivatives) or ceres::DynamicNumericDiffCostFunction (central differences
/// with RefineOptions::relative_step). Every RMS analysis it runs increments *evaluations. The
/// caller owns the result; `scorer` must outlive it.
ceres::CostFunction* make_refine_cost(const Scorer& scorer, const RefineOptions& options, bool exact,
                                      std::uint64_t* evaluations, const RefineState& state);
/// The same with λ = 0, unit scales, μ = options.penalty_start, f_ref = −1.
ceres::CostFunction* make_refine_cost(const Scorer& scorer, const RefineOptions& options, bool exact,
                                      std::uint64_t* evaluations);

}  // namespace isd::optim
