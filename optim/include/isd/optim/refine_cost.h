// isd/optim/refine_cost.h — the Ceres cost functions of optim::refine, exposed for tests and
// benchmarks (compare the exact Jacobian with central differences of the same residuals). Using
// them needs Ceres (the caller links Ceres::ceres); the rest of isd_optim does not expose it.
#pragma once

#include "isd/optim/optimize.h"

#include <cstdint>
#include <string>

namespace ceres {
class CostFunction;
}

namespace isd::optim {

/// Whether refine() uses the exact Jacobian for this problem and these options (covariance method,
/// a model with linear_p, no engineering constraints, RefineOptions::exact_derivatives); otherwise
/// the reason in `why`.
bool refine_uses_exact_derivatives(const Scorer& scorer, const RefineOptions& options, std::string* why = nullptr);

/// The refinement's residual block over the normalised variables u ∈ [0, 1]^n (one parameter block
/// of n = variables.size()): the analytic cost function (`exact`, requires
/// refine_uses_exact_derivatives) or ceres::DynamicNumericDiffCostFunction (central differences
/// with RefineOptions::relative_step). Every RMS analysis it runs increments *evaluations. The
/// caller owns the result; `scorer` must outlive it.
ceres::CostFunction* make_refine_cost(const Scorer& scorer, const RefineOptions& options, bool exact,
                                      std::uint64_t* evaluations);

}  // namespace isd::optim
