// Private to isd_sim: the small-matrix linear algebra of the covariance methods — the Lyapunov
// solver (symmetric Kronecker system, factorisation kept for further right-hand sides), the road
// augmentation z = [x; q] and the stationary covariance of a linearisation with its stability
// verdict. A header because it is a template on the matrices' stack bound (covariance.cpp and
// equivalent_linearization.cpp instantiate it).
#pragma once

#include "analysis_internal.hpp"
#include "lyapunov_trust.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace isd::sim::detail {

// ------------------------------------------------------------------------------------------------
// Linear algebra on small matrices. MaxN = 12 keeps everything on the stack (the 6-state augmented
// series model needs 6); larger models take the heap path (MaxN = Dynamic).
// ------------------------------------------------------------------------------------------------
constexpr int kStackMax = 12;

/// The higher-precision rerun of a Lyapunov solve whose double answer was not trusted
/// (lyapunov_trust.hpp): level 0 = double was enough, 1 = long double, 2 = __float128.
struct TrustedSolve {
  int level = 0;
  PreciseLyapunov<long double> ld;
  PreciseLyapunov<__float128> qd;
  void dvar(const double* dA, const double* db, const double* dC, double* out) const {
    if (level == 1)
      ld.dvar(dA, db, dC, out);
    else
      qd.dvar(dA, db, dC, out);
  }
};

template <int MaxN>
struct LA {
  static constexpr int kMaxN = MaxN;
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MaxN, MaxN>;
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MaxN, 1>;

  /// The factorised operator of lyapunov() (row interchanges, multipliers below the diagonal, U on
  /// and above), kept so that further equations A X + X Aᵀ + Q = 0 with the same A — the
  /// sensitivity equations of the covariance gradient — cost one permutation, one forward and one
  /// back substitution each instead of a new elimination.
  struct LyapunovFactor {
    int n = 0, N = 0;
    std::vector<double> LU;  // N × N, row-major
    std::vector<int> piv;    // step c swapped rows c and piv[c]

    /// Solves A X + X Aᵀ + Q = 0 for symmetric Q given packed as r[k] = −Q_ij, k = idx(i, j), i ≤ j
    /// (row by row, j from i: the order of lyapunov()'s unknowns); X replaces r in the same
    /// packing. False when the solution is not finite.
    bool solve_packed(double* r) const {
      // P·rhs first (all interchanges, in order), then L and U: the multipliers were swapped with
      // their rows, so L is that of the fully permuted matrix (LAPACK's getrf/getrs convention).
      for (int c = 0; c < N; ++c)
        if (piv[static_cast<size_t>(c)] != c) std::swap(r[c], r[piv[static_cast<size_t>(c)]]);
      for (int c = 0; c < N; ++c) {
        const double rc = r[c];
        if (rc == 0) continue;
        for (int k = c + 1; k < N; ++k) r[k] -= LU[static_cast<size_t>(k * N + c)] * rc;
      }
      bool finite = true;
      for (int c = N - 1; c >= 0; --c) {
        const double* row = LU.data() + static_cast<size_t>(c * N);
        double acc = r[c];
        for (int k = c + 1; k < N; ++k) acc -= row[k] * r[k];
        r[c] = acc / row[c];
        finite = finite && std::isfinite(r[c]);
      }
      return finite;
    }
  };

  /// Solves A P + P Aᵀ + b bᵀ = 0 and, with the same factorisation, A X + X Aᵀ + I = 0, as the
  /// symmetric Kronecker system in the n(n+1)/2 unknowns P_ij, i ≤ j:
  ///   Σ_k A_ik P_kj + Σ_k A_jk P_ik = −Q_ij.
  /// It is uniquely solvable iff no two eigenvalues of A sum to zero. X is the stability
  /// certificate (Lyapunov's theorem: A is Hurwitz iff X is positive definite), which spares an
  /// eigenvalue computation on the fast path. Gaussian elimination with partial pivoting on a
  /// stack buffer (N ≤ 78 for MaxN = 12): Eigen's blocked LU costs more than the arithmetic here.
  /// Returns false when the system is singular or the solution is not finite. With `keep`, the
  /// factorisation is copied out for further right-hand sides (P and X are the same either way).
  static bool lyapunov(const Mat& A, const Vec& b, Mat& P, Mat* X, LyapunovFactor* keep = nullptr) {
    const int n = static_cast<int>(A.rows());
    const int N = n * (n + 1) / 2;
    const int W = N + 2;  // [M | −b bᵀ | −I]
    constexpr int kBuf = MaxN == Eigen::Dynamic ? 1 : (MaxN * (MaxN + 1) / 2) * (MaxN * (MaxN + 1) / 2 + 2);
    double stack_buf[kBuf];
    std::vector<double> heap_buf;
    double* M = stack_buf;
    if (MaxN == Eigen::Dynamic || N * W > kBuf) {
      heap_buf.assign(static_cast<size_t>(N) * static_cast<size_t>(W), 0.0);
      M = heap_buf.data();
    } else {
      std::fill(M, M + N * W, 0.0);
    }
    auto idx = [n](int i, int j) {
      if (i > j) std::swap(i, j);
      return i * n - i * (i - 1) / 2 + (j - i);
    };
    for (int i = 0; i < n; ++i)
      for (int j = i; j < n; ++j) {
        double* row = M + idx(i, j) * W;
        for (int k = 0; k < n; ++k) {
          row[idx(k, j)] += A(i, k);
          row[idx(i, k)] += A(j, k);
        }
        row[N] = -b(i) * b(j);
        row[N + 1] = i == j ? -1.0 : 0.0;
      }
    for (int c = 0; c < N; ++c) {
      int piv = c;
      double best = std::fabs(M[c * W + c]);
      for (int r = c + 1; r < N; ++r)
        if (std::fabs(M[r * W + c]) > best) best = std::fabs(M[r * W + c]), piv = r;
      if (!(best > 0)) return false;
      if (keep != nullptr) keep->piv.push_back(piv);
      // Columns left of c hold the multipliers of earlier steps; they move with their rows when
      // the factorisation is kept (they are never read otherwise).
      if (piv != c)
        for (int k = keep != nullptr ? 0 : c; k < W; ++k) std::swap(M[c * W + k], M[piv * W + k]);
      const double inv = 1.0 / M[c * W + c];
      for (int r = c + 1; r < N; ++r) {
        const double f = M[r * W + c] * inv;
        M[r * W + c] = f;  // the multiplier, in the place its elimination zeroed
        if (f == 0) continue;
        for (int k = c + 1; k < W; ++k) M[r * W + k] -= f * M[c * W + k];
      }
    }
    if (keep != nullptr) {
      keep->n = n;
      keep->N = N;
      keep->LU.resize(static_cast<size_t>(N) * static_cast<size_t>(N));
      for (int r = 0; r < N; ++r) std::copy(M + r * W, M + r * W + N, keep->LU.begin() + r * N);
    }
    for (int c = N - 1; c >= 0; --c) {
      const double* row = M + c * W;
      double s0 = row[N], s1 = row[N + 1];
      for (int k = c + 1; k < N; ++k) {
        s0 -= row[k] * M[k * W + N];
        s1 -= row[k] * M[k * W + N + 1];
      }
      M[c * W + N] = s0 / row[c];
      M[c * W + N + 1] = s1 / row[c];
    }
    P.resize(n, n);
    if (X != nullptr) X->resize(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = i; j < n; ++j) {
        const double pv = M[idx(i, j) * W + N], xv = M[idx(i, j) * W + N + 1];
        if (!std::isfinite(pv) || !std::isfinite(xv)) return false;
        P(i, j) = P(j, i) = pv;
        if (X != nullptr) (*X)(i, j) = (*X)(j, i) = xv;
      }
    return true;
  }

  /// The eigenvalue of A with the largest real part (for the message of an unstable design).
  static std::complex<double> rightmost_eigenvalue(const Mat& A) {
    Eigen::EigenSolver<Mat> es(A, /*computeEigenvectors=*/false);
    if (es.info() != Eigen::Success || A.rows() == 0) return {std::numeric_limits<double>::quiet_NaN(), 0.0};
    const auto& ev = es.eigenvalues();
    int worst = 0;
    for (int i = 1; i < ev.size(); ++i)
      if (ev(i).real() > ev(worst).real()) worst = i;
    return ev(worst);
  }

  /// The augmented system z = [x; q]: A_aug, the noise column b_w (unit-intensity w) and C_aug = [C, D_q].
  struct Aug {
    Mat A, C;
    Vec b;
  };
  static void augment(int n, int ny, const double* A, const double* B, const double* C, const double* D, double a,
                      double g, int input_order, Aug& out) {
    const int m = n + 1;
    out.A.setZero(m, m);
    out.b.setZero(m);
    out.C.setZero(ny, m);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) out.A(i, j) = A[i * n + j];
      out.A(i, n) = B[i * 3 + 0] - (input_order >= 1 ? a * B[i * 3 + 1] : 0.0);
      out.b(i) = input_order >= 1 ? g * B[i * 3 + 1] : 0.0;
    }
    out.A(n, n) = -a;
    out.b(n) = g;
    for (int o = 0; o < ny; ++o) {
      for (int j = 0; j < n; ++j) out.C(o, j) = C[o * n + j];
      out.C(o, n) = D[o * 3 + 0];
    }
  }

  /// The stationary covariance of the augmented system, or a status: Unstable with the offending
  /// eigenvalue when the Lyapunov certificate X is not positive definite (or the system is singular,
  /// e.g. an eigenvalue at 0 from a cyclic coordinate).
  static bool solve_stationary(const Model& model, const Aug& aug, RmsMethod method, const char* what, Mat& P,
                               RmsResult& out, LyapunovFactor* keep = nullptr) {
    Mat X;
    if (keep != nullptr) keep->piv.clear();
    if (lyapunov(aug.A, aug.b, P, &X, keep) && Eigen::LLT<Mat>(X).info() == Eigen::Success) return true;
    const std::complex<double> bad = rightmost_eigenvalue(aug.A);
    std::string msg = std::string(what) + " of '" + model.name() + "' is not asymptotically stable: eigenvalue " +
                      format_complex(bad) + " has Re >= 0";
    if (bad.real() < 0)
      msg = std::string(what) + " of '" + model.name() +
            "' is numerically marginal: the Lyapunov equation has no positive definite solution "
            "(rightmost eigenvalue " +
            format_complex(bad) + ")";
    out = failure(method, Status::Unstable, msg);
    return false;
  }

  /// c_o P c_oᵀ per output. A negative variance is never clamped: the output becomes NaN, the
  /// result is refused (Unsupported, reason "ill-conditioned") and a note says which output.
  static void output_rms(const Aug& aug, const Mat& P, RmsResult& r) {
    for (int o = 0; o < aug.C.rows(); ++o) {
      const double var = aug.C.row(o) * P * aug.C.row(o).transpose();
      r.rms[o] = var >= 0 ? std::sqrt(var) : std::numeric_limits<double>::quiet_NaN();
      if (var < 0) refuse_output(r, o, "its computed variance is negative");
    }
  }

  static void refuse_output(RmsResult& r, int o, const std::string& why) {
    r.rms[static_cast<size_t>(o)] = std::numeric_limits<double>::quiet_NaN();
    r.status = Status::Unsupported;
    r.reason = "ill-conditioned";
    r.notes.push_back("output " + std::to_string(o) + " refused: " + why);
  }

  /// The linearisation at p, augmented with the road filter, its stationary covariance P and the
  /// output RMS in r (false, with r the failure, when it has none). F: keep the factorisation.
  /// Every value is checked (lyapunov_trust.hpp): when double's error bound is too wide the solve
  /// reruns in long double, then __float128 (T records which; P is then the trusted solution
  /// rounded to double), and outputs that even that cannot give to kVarianceTolerance are refused.
  static bool stationary(const Model& model, const double* p, const double* cache, const RoadSpec& road, Aug& aug,
                         Mat& P, RmsResult& r, LyapunovFactor* F = nullptr, TrustedSolve* T = nullptr) {
    const int n = model.n_states(), ny = model.n_outputs();
    Scratch& s = scratch();
    s.A.resize(static_cast<size_t>(n * n));
    s.B.resize(static_cast<size_t>(n * 3));
    s.C.resize(static_cast<size_t>(ny * n));
    s.D.resize(static_cast<size_t>(ny * 3));
    model->linear(p, cache, s.A.data(), s.B.data(), s.C.data(), s.D.data());
    augment(n, ny, s.A.data(), s.B.data(), s.C.data(), s.D.data(), road.pole(), road.gain(), model->input_order, aug);
    return checked_stationary(model, cache, aug, P, r, F, T);
  }

  /// The checked solve of stationary() for an augmented system `aug` built from the model's
  /// linearisation in scratch() (the filtered road's above, the white-velocity road's in
  /// white_velocity.cpp): the same error bounds, reruns in higher precision and refusals.
  static bool checked_stationary(const Model& model, const double* cache, const Aug& aug, Mat& P, RmsResult& r,
                                 LyapunovFactor* F = nullptr, TrustedSolve* T = nullptr) {
    const int n = model.n_states(), ny = model.n_outputs();
    Scratch& s = scratch();
    r.method = RmsMethod::Covariance;
    thread_local LyapunovFactor own;
    thread_local TrustedSolve own_trusted;
    LyapunovFactor& f = F != nullptr ? *F : own;
    TrustedSolve& t = T != nullptr ? *T : own_trusted;
    t.level = 0;
    f.piv.clear();
    const int m = n + 1;
    // Outputs that use q̇ directly are white noise (infinite) whatever P is: not checked.
    std::vector<char> skip(static_cast<size_t>(ny), 0);
    for (int o = 0; o < ny; ++o)
      skip[static_cast<size_t>(o)] = model->output_input_order[o] >= 1 || s.D[o * 3 + 1] != 0 || s.D[o * 3 + 2] != 0;
    Mat X;
    r.rms.resize(static_cast<size_t>(ny));
    if (lyapunov(aug.A, aug.b, P, &X, &f) && Eigen::LLT<Mat>(X).info() == Eigen::Success) {
      output_rms(aug, P, r);
      if (r.ok()) {
        // The fast path: double's own bound, with the factors at hand.
        thread_local std::vector<double> Ad, bd, Cd, Pd, var, err;
        flatten(aug, P, Ad, bd, Cd, Pd);
        double kappa = 0;
        variance_errors<double>(m, Ad.data(), bd.data(), Cd.data(), ny, Pd.data(),
                                KronView<double>{f.N, f.LU.data(), f.piv.data()}, skip, var, err, kappa);
        bool all = true;
        for (int o = 0; o < ny; ++o)
          all = all && (skip[static_cast<size_t>(o)] ||
                        variance_trusted(var[static_cast<size_t>(o)], err[static_cast<size_t>(o)]));
        if (all) return finish(model, cache, P, r);
      }
    }
    // The slow path. A design with an eigenvalue at Re >= 0 has no stationary covariance at all.
    const std::complex<double> bad = rightmost_eigenvalue(aug.A);
    if (!(bad.real() < 0)) {
      r = failure(r.method, Status::Unstable,
                  "the linearisation of '" + model.name() + "' is not asymptotically stable: eigenvalue " +
                      format_complex(bad) + " has Re >= 0");
      return false;
    }
    r = RmsResult{};
    r.method = RmsMethod::Covariance;
    r.rms.assign(static_cast<size_t>(ny), 0.0);
    thread_local std::vector<double> Ad, bd, Cd, Pd;
    flatten(aug, P, Ad, bd, Cd, Pd);
    bool done = false;
    std::vector<double> var(static_cast<size_t>(ny)), err(static_cast<size_t>(ny));
    double kappa = 0;
    auto take = [&](const auto& pl) {
      kappa = static_cast<double>(pl.kappa);
      for (int o = 0; o < ny; ++o) {
        var[static_cast<size_t>(o)] = static_cast<double>(pl.var[static_cast<size_t>(o)]);
        err[static_cast<size_t>(o)] = static_cast<double>(pl.err[static_cast<size_t>(o)]);
      }
      for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) P(i, j) = static_cast<double>(pl.P[static_cast<size_t>(i * m + j)]);
      bool all = true;
      for (int o = 0; o < ny; ++o)
        all = all && (skip[static_cast<size_t>(o)] ||
                      variance_trusted(pl.var[static_cast<size_t>(o)], pl.err[static_cast<size_t>(o)]));
      return all;
    };
    bool stable = false;
    if (t.ld.run(m, Ad.data(), bd.data(), ny, Cd.data(), skip) && t.ld.stable) {
      t.level = 1;
      stable = true;
      done = take(t.ld);
    }
    if (!done && t.qd.run(m, Ad.data(), bd.data(), ny, Cd.data(), skip) && t.qd.stable) {
      t.level = 2;
      stable = true;
      take(t.qd);
    }
    const double margin = stability_margin(aug.A);
    if (!stable) {
      std::ostringstream os;
      os << "the linearisation of '" << model.name()
         << "' is numerically marginal: the Lyapunov equation has no positive definite solution even in quadruple "
            "precision (rightmost eigenvalue "
         << format_complex(bad) << ", stability margin |Re λ_slow|/|λ_fast| = " << margin << ")";
      r = failure(r.method, Status::Unstable, os.str());
      return false;
    }
    for (int o = 0; o < ny; ++o) {
      const auto k = static_cast<size_t>(o);
      if (skip[k]) continue;
      if (variance_trusted(var[k], err[k])) {
        r.rms[k] = std::sqrt(var[k]);
        continue;
      }
      std::ostringstream os;
      os.precision(3);
      if (var[k] < -err[k])
        os << "its variance is negative beyond rounding (" << var[k] << " ± " << err[k] << ")";
      else if (std::isinf(err[k]))
        os << "the Lyapunov operator's condition number (kappa_1 ~ " << kappa
           << ") is beyond what quadruple precision can bound";
      else
        os << "its variance " << var[k] << " has an error bound of " << err[k] << " even in quadruple precision, over "
           << kVarianceTolerance << " relative";
      refuse_output(r, o, os.str());
      r.notes.back() = std::string(model->output_names[o]) + " refused (ill-conditioned): " + os.str();
    }
    if (!r.ok()) {
      std::ostringstream os;
      os.precision(3);
      os << "the covariance of '" << model.name()
         << "' is ill-conditioned (stability margin |Re λ_slow|/|λ_fast| = " << margin << "): ";
      bool first = true;
      for (int o = 0; o < ny; ++o)
        if (std::isnan(r.rms[static_cast<size_t>(o)]))
          os << (first ? "" : ", ") << model->output_names[o], first = false;
      os << " cannot be computed to " << kVarianceTolerance / 2 << " relative; use --method simulation";
      r.message = os.str();
    }
    finish(model, cache, P, r);
    return r.ok();
  }

  static void flatten(const Aug& aug, const Mat& P, std::vector<double>& Ad, std::vector<double>& bd,
                      std::vector<double>& Cd, std::vector<double>& Pd) {
    const int m = static_cast<int>(aug.A.rows()), ny = static_cast<int>(aug.C.rows());
    Ad.resize(static_cast<size_t>(m * m));
    bd.resize(static_cast<size_t>(m));
    Cd.resize(static_cast<size_t>(ny * m));
    Pd.resize(static_cast<size_t>(m * m));
    for (int i = 0; i < m; ++i) {
      bd[static_cast<size_t>(i)] = aug.b(i);
      for (int j = 0; j < m; ++j) {
        Ad[static_cast<size_t>(i * m + j)] = aug.A(i, j);
        Pd[static_cast<size_t>(i * m + j)] = P(i, j);
      }
    }
    for (int o = 0; o < ny; ++o)
      for (int j = 0; j < m; ++j) Cd[static_cast<size_t>(o * m + j)] = aug.C(o, j);
  }

  /// min |Re λ| / max |λ| over the eigenvalues of A (for the messages of near-marginal designs).
  static double stability_margin(const Mat& A) {
    Eigen::EigenSolver<Mat> es(A, /*computeEigenvectors=*/false);
    if (es.info() != Eigen::Success || A.rows() == 0) return std::numeric_limits<double>::quiet_NaN();
    double slow = std::numeric_limits<double>::infinity(), fast = 0;
    for (int i = 0; i < es.eigenvalues().size(); ++i) {
      slow = std::min(slow, std::fabs(es.eigenvalues()(i).real()));
      fast = std::max(fast, std::abs(es.eigenvalues()(i)));
    }
    return fast > 0 ? slow / fast : std::numeric_limits<double>::quiet_NaN();
  }

  /// White-noise outputs and the note on a nonlinear network (the linearisation is what is solved).
  /// The probe: f at the 1-σ state (√P_ii, road at rest) against A x. A network declared nonlinear
  /// whose force laws are linear at these parameters (a cubic spring with eps = 0) gets no note.
  static bool finish(const Model& model, const double* cache, const Mat& P, RmsResult& r) {
    Scratch& s = scratch();
    mark_white_outputs(model, s.D.data(), r);
    if (!model->is_nonlinear) return true;
    const int n = model.n_states();
    std::vector<double> x(static_cast<size_t>(n)), f(static_cast<size_t>(n));
    const double u[3] = {0, 0, 0};
    for (int i = 0; i < n; ++i) x[static_cast<size_t>(i)] = std::sqrt(std::fabs(P(i, i)));
    model->rhs(cache, x.data(), u, f.data());
    double diff = 0, scale = 0;
    for (int i = 0; i < n; ++i) {
      double ax = 0;
      for (int j = 0; j < n; ++j) ax += s.A[static_cast<size_t>(i * n + j)] * x[static_cast<size_t>(j)];
      diff = std::max(diff, std::fabs(f[static_cast<size_t>(i)] - ax));
      scale = std::max(scale, std::fabs(ax));
    }
    if (!(diff <= 1e-9 * scale)) r.notes.push_back(kLinearisationNote);
    if (model->is_nonlinear == 2) {
      const EquilibriumKink k = probe_equilibrium(model, cache, s.A.data(), x.data());
      if (k == EquilibriumKink::Kink) r.notes.push_back(kKinkNote);
      if (k == EquilibriumKink::Jump) {
        // A force that jumps at rest (Coulomb friction) has no linearisation: no number to print.
        r.status = Status::Unsupported;
        r.reason = "discontinuous-at-equilibrium";
        r.message = "the covariance method cannot linearise '" + std::string(model.name()) +
                    "': a force law jumps at the static equilibrium (sign(...) at zero deflection); use "
                    "--method equivalent-linearization or --method simulation";
        r.rms.clear();
        return false;
      }
    }
    return true;
  }
};

template <class Fn>
auto with_linear_algebra(const Model& model, Fn&& fn) {
  if (model.n_states() + 1 <= kStackMax && model.n_outputs() <= kStackMax) return fn(LA<kStackMax>{});
  return fn(LA<Eigen::Dynamic>{});
}

}  // namespace isd::sim::detail
