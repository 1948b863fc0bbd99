// Gaussian equivalent (statistical) linearisation of a nonlinear model under the random road
// (docs/analysis.md): the covariance method iterated on the expected Jacobians.
#include "isd/sim/analysis.h"

#include "analysis_internal.hpp"
#include "isd/sim/inputs.h"
#include "isd/sim/signals.h"
#include "lyapunov.hpp"
#include "white_velocity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace isd::sim {
using namespace detail;

namespace {

template <int MaxN>
struct EquivalentLinearization : LA<MaxN> {
  using Base = LA<MaxN>;
  using Base::augment;
  using Base::output_rms;
  using Base::solve_stationary;
  using Base::stationary;
  using typename Base::Aug;

  using typename Base::Mat;

  /// Gaussian statistical linearisation: with z ~ N(0, P), A_eq = E[∂f/∂x], B_eq = E[∂f/∂u],
  /// C_eq = E[∂h/∂x], D_eq = E[∂h/∂u], by the 2m-point rule z = ±√m S e_i (S Sᵀ = P): it matches the
  /// first three moments of N(0, P), so it is exact for Jacobians that are quadratic in z (cubic
  /// forces). Iterate P ← lyap(A_eq(P)) from the linearisation about 0 until P stops changing.
  static RmsResult equivalent(const Model& model, const double* p, const double* cache, const RoadSpec& road,
                              const EqlOptions& opt) {
    const RmsMethod method = RmsMethod::EquivalentLinearization;
    const int n = model.n_states(), ny = model.n_outputs(), m = n + 1;
    const double a = road.pole();
    Scratch& s = scratch();
    s.A.resize(static_cast<size_t>(n * n));
    s.B.resize(static_cast<size_t>(n * 3));
    s.C.resize(static_cast<size_t>(ny * n));
    s.D.resize(static_cast<size_t>(ny * 3));
    s.jx.resize(static_cast<size_t>(n * n));
    s.ju.resize(static_cast<size_t>(n * 3));
    s.ojx.resize(static_cast<size_t>(ny * n));
    s.oju.resize(static_cast<size_t>(ny * 3));
    model->linear(p, cache, s.A.data(), s.B.data(), s.C.data(), s.D.data());
    Aug aug;
    RmsResult r;
    if (!augment_road<MaxN>(model, s.A.data(), s.B.data(), s.C.data(), s.D.data(), road, method, aug, r)) return r;
    r.method = method;
    Mat P;
    if (!solve_stationary(model, aug, method, "the linearisation about zero", P, r)) return r;

    std::vector<double> x(static_cast<size_t>(n));
    double rel = std::numeric_limits<double>::infinity();
    int it = 0;
    while (it < opt.max_iterations && !(rel < opt.tolerance)) {
      ++it;
      Eigen::SelfAdjointEigenSolver<Mat> es(P);
      const Mat S = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
      std::fill(s.A.begin(), s.A.end(), 0.0);
      std::fill(s.B.begin(), s.B.end(), 0.0);
      std::fill(s.C.begin(), s.C.end(), 0.0);
      std::fill(s.D.begin(), s.D.end(), 0.0);
      const double spread = std::sqrt(static_cast<double>(m)), w = 1.0 / (2.0 * m);
      if (model->is_nonlinear == 2) {
        // abs, sign, min, max: the sigma points would step across the kinks (a bump stop's slope
        // would come out as a step function of σ); nonsmooth.cpp integrates them exactly.
        std::vector<double> Pr(static_cast<size_t>(m * m)), Sr(static_cast<size_t>(m * m));
        for (int i = 0; i < m; ++i)
          for (int j = 0; j < m; ++j)
            Pr[static_cast<size_t>(i * m + j)] = P(i, j), Sr[static_cast<size_t>(i * m + j)] = S(i, j);
        std::string why;
        if (!nonsmooth_expected_jacobian(model, p, cache, a, Pr.data(), Sr.data(), s.A.data(), s.B.data(), s.C.data(),
                                         s.D.data(), why)) {
          r.status = Status::Unsupported;
          r.reason = "non-smooth-directions";
          r.message =
              "equivalent linearisation of '" + std::string(model.name()) + "': " + why + "; use --method simulation";
          r.rms.clear();
          return r;
        }
      }
      for (int col = 0; col < m && model->is_nonlinear != 2; ++col)
        for (double sign : {1.0, -1.0}) {
          for (int j = 0; j < n; ++j) x[static_cast<size_t>(j)] = sign * spread * S(j, col);
          const double q = sign * spread * S(n, col);
          // q̇ at its conditional mean given q (f0 = 0: q is the dummy state, 0; see white_velocity.hpp)
          const double u[ISD_N_INPUTS] = {q, -a * q, 0.0};
          model->jac_x(p, cache, x.data(), u, s.jx.data());
          model->jac_u(p, cache, x.data(), u, s.ju.data());
          model->out_jac_x(p, cache, x.data(), u, s.ojx.data());
          model->out_jac_u(p, cache, x.data(), u, s.oju.data());
          for (size_t k = 0; k < s.A.size(); ++k) s.A[k] += w * s.jx[k];
          for (size_t k = 0; k < s.B.size(); ++k) s.B[k] += w * s.ju[k];
          for (size_t k = 0; k < s.C.size(); ++k) s.C[k] += w * s.ojx[k];
          for (size_t k = 0; k < s.D.size(); ++k) s.D[k] += w * s.oju[k];
        }
      if (!augment_road<MaxN>(model, s.A.data(), s.B.data(), s.C.data(), s.D.data(), road, method, aug, r)) {
        r.message += " (equivalent linearisation, iteration " + std::to_string(it) + ")";
        return r;
      }
      Mat Pn;
      if (!solve_stationary(model, aug, method, "the equivalent linearisation", Pn, r)) {
        r.message += " (iteration " + std::to_string(it) + ")";
        return r;
      }
      const double scale = Pn.norm();
      rel = scale > 0 ? (Pn - P).norm() / scale : 0.0;
      P = Pn;
    }
    r.iterations = it;
    if (!(rel < opt.tolerance)) {
      std::ostringstream os;
      os << "equivalent linearisation of '" << model.name() << "' did not converge in " << opt.max_iterations
         << " iterations (last relative change of the covariance " << rel << ")";
      r.status = Status::Diverged;
      r.message = os.str();
      return r;
    }
    r.rms.resize(static_cast<size_t>(ny));
    output_rms(aug, P, r);
    mark_white_outputs(model, s.D.data(), r);
    return r;
  }
};

}  // namespace

RmsResult rms_equivalent_linearization(const Model& model, const std::vector<double>& p, const RoadSpec& road,
                                       const EqlOptions& options) {
  if (road.signals) {  // as for several inputs below: a linear model is its own linearisation
    if (model->is_nonlinear)
      return failure(RmsMethod::EquivalentLinearization, Status::Unsupported,
                     "model '" + model.name() +
                         "' has signal inputs: the equivalent linearisation is not implemented for them (use "
                         "--method simulation)");
    RmsResult r = rms_signals_covariance(model, p, road, *road.signals);
    r.method = RmsMethod::EquivalentLinearization;
    return r;
  }
  if (several_inputs(model)) {
    // A linear model's equivalent linearisation is the model itself; a nonlinear one of several
    // inputs is not supported yet.
    if (model->is_nonlinear)
      return failure(RmsMethod::EquivalentLinearization, Status::Unsupported,
                     "model '" + model.name() +
                         "' has several inputs: the equivalent linearisation is not implemented for it (use "
                         "--method simulation)");
    RmsResult r = rms_inputs_covariance(model, p, road);
    r.method = RmsMethod::EquivalentLinearization;
    return r;
  }
  check_sizes(model, p);
  road.validate();
  if (options.max_iterations < 1) throw std::invalid_argument("equivalent linearisation: max_iterations must be >= 1");
  const RmsMethod method = RmsMethod::EquivalentLinearization;
  RmsResult out;
  if (!road_order_supported(model, method, out)) return out;
  std::vector<double> cache(static_cast<size_t>(std::max(model->n_cache, 1)));
  if (!prepare_into(model, p.data(), cache.data(), method, out)) return out;
  return with_linear_algebra(model, [&](auto la) {
    return EquivalentLinearization<decltype(la)::kMaxN>::equivalent(model, p.data(), cache.data(), road, options);
  });
}

}  // namespace isd::sim
