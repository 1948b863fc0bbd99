// Private to isd_sim: how the covariance method decides that a variance can be trusted
// (docs/analysis.md, "How isd decides that a number can be trusted").
//
// X̂ from Bartels–Stewart (lyapunov_schur.hpp) has a small residual R = A X̂ + X̂ Aᵀ + Q, but its
// error E = X̂ − X solves A E + E Aᵀ = R and can be large when the Lyapunov operator is
// ill-conditioned (a near-marginal mode, a badly scaled A). An output's variance is a linear
// functional var_o = ⟨W_o, X⟩ (W_o = c_oᵀ c_o, or a sum of such terms for delayed roads), so its
// error is ⟨W_o, E⟩. isd computes R in double-double (or __float128 when refining) from the double
// X̂ — exact to far below the size that matters — solves for the correction Ê with the same Schur factors, and
// takes d_o = ⟨W_o, Ê⟩ as the error of var_o. That is exact to first order in κ·u (the relative
// error of the corrector); it is used as the bound only when ‖Ê‖/‖X̂‖ ≤ 1e-6 (the solve is far
// from its conditioning limit, so the estimate itself is right to a few digits), with a margin.
// Otherwise the solution is refined: X ← X − Ê with X kept in long double and residuals in long
// double (level 1, double Schur corrections), then with X and residuals in __float128 and the
// corrections from a long double Schur form (level 2). An output is trusted when its correction
// contracts from one step to the next and is below kVarianceTolerance; refinement that does not
// contract for an output leaves it refused. The observed contraction is the conditioning test: an
// output that does not observe a near-marginal mode converges even when that mode's part of X
// does not (PITFALLS).
#pragma once

#include "analysis_internal.hpp"
#include "lyapunov_schur.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace isd::sim::detail {

/// Relative error allowed in a variance (the RMS then has half of it, 1e-8): docs/analysis.md.
constexpr double kVarianceTolerance = 2e-8;

template <class T>
inline T tabs(T v) {
  return v < 0 ? -v : v;
}

/// Unit roundoff of T (half the machine epsilon): 2⁻⁵³, 2⁻⁶⁴ (x87 long double), 2⁻¹¹³ (binary128).
template <class T>
inline T unit_roundoff() {
  T u = 1;
  while (T(1) + u / 2 != T(1)) u /= 2;  // the smallest power of two with 1 + u ≠ 1 is the epsilon
  return u / 2;
}

/// Whether a variance with this bound is trusted: relative error within kVarianceTolerance, or an
/// exact zero (an output the state never reaches).
template <class T>
inline bool variance_trusted(T var, T err) {
  if (!(err == err) || err == T(std::numeric_limits<double>::infinity())) return false;
  if (var == 0 && err == 0) return true;
  return var > 0 && err <= T(kVarianceTolerance) * var;
}

/// The distance from the imaginary axis below which an eigenvalue's real part cannot be told from
/// 0: the computed Schur form is exact for some A + E with ‖E‖_F of a few n u ‖A‖_F (Householder
/// reduction and QR sweeps), and a well-conditioned eigenvalue moves by about ‖E‖. An undamped mode
/// (no damper on its path) comes out of the Schur form with Re λ = ±1e-14-ish: without this test the
/// stability verdict is decided by rounding and the Lyapunov solve divides by λ_i + λ_j ≈ 0.
inline double marginal_tolerance(int n, double norm_frobenius) {
  return 16.0 * static_cast<double>(std::max(n, 1)) * unit_roundoff<double>() * norm_frobenius;
}

/// One term α lᵀ X r of an output's variance.
struct VarianceTerm {
  int out = 0;
  double alpha = 1;
  std::vector<double> l, r;
};

/// R = M X + X Mᵀ + Q in precision H (M, Q double or H, row-major n×n; X in H).
template <class H, class MT, class QT, class XT>
void lyapunov_residual(int n, const MT* M, const QT* Q, const XT* X, std::vector<H>& R) {
  std::vector<H> MX(static_cast<size_t>(n * n), H(0));
  for (int i = 0; i < n; ++i) {
    H* row = MX.data() + static_cast<size_t>(i * n);
    for (int k = 0; k < n; ++k) {
      const H m = H(M[i * n + k]);
      if (m == H(0)) continue;
      const XT* xk = X + static_cast<size_t>(k * n);
      for (int j = 0; j < n; ++j) row[j] += m * H(xk[j]);
    }
  }
  R.resize(static_cast<size_t>(n * n));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      R[static_cast<size_t>(i * n + j)] =
          MX[static_cast<size_t>(i * n + j)] + MX[static_cast<size_t>(j * n + i)] + H(Q[i * n + j]);
}

/// R = M X + X Mᵀ + Q for double M, Q, X, rounded to double from a double-double evaluation:
/// every product split exactly (Dekker: a = a_hi + a_lo with 26-bit halves, so each partial product
/// is exact) and every sum error-free (Knuth's TwoSum), the errors gathered in a second double.
/// About 2⁻¹⁰⁶ relative to the terms, as accurate as long double and more, and vectorisable over
/// the columns (the x87 long double loop is not): the fast path's residual.
inline void lyapunov_residual_dd(int n, const double* M, const double* Q, const double* X, std::vector<double>& R) {
  const auto nn = static_cast<size_t>(n) * static_cast<size_t>(n);
  thread_local std::vector<double> xh, xl, sh, sl;
  xh.resize(nn);
  xl.resize(nn);
  sh.assign(nn, 0.0);
  sl.assign(nn, 0.0);
  constexpr double kSplit = 134217729.0;  // 2²⁷ + 1
  for (size_t k = 0; k < nn; ++k) {
    const double c = kSplit * X[k];
    xh[k] = c - (c - X[k]);
    xl[k] = X[k] - xh[k];
  }
  for (int i = 0; i < n; ++i) {
    double* hi = sh.data() + static_cast<size_t>(i) * static_cast<size_t>(n);
    double* lo = sl.data() + static_cast<size_t>(i) * static_cast<size_t>(n);
    for (int k = 0; k < n; ++k) {
      const double m = M[static_cast<size_t>(i) * static_cast<size_t>(n) + static_cast<size_t>(k)];
      if (m == 0) continue;
      const double c = kSplit * m, mh = c - (c - m), ml = m - mh;
      const double* x = X + static_cast<size_t>(k) * static_cast<size_t>(n);
      const double* ph = xh.data() + static_cast<size_t>(k) * static_cast<size_t>(n);
      const double* pl = xl.data() + static_cast<size_t>(k) * static_cast<size_t>(n);
      for (int j = 0; j < n; ++j) {
        const double p = m * x[j];
        const double e = ((mh * ph[j] - p) + mh * pl[j] + ml * ph[j]) + ml * pl[j];
        const double a = hi[j], s = a + p, bb = s - a;
        lo[j] += ((a - (s - bb)) + (p - bb)) + e;
        hi[j] = s;
      }
    }
  }
  R.resize(nn);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const size_t ij = static_cast<size_t>(i) * static_cast<size_t>(n) + static_cast<size_t>(j);
      const size_t ji = static_cast<size_t>(j) * static_cast<size_t>(n) + static_cast<size_t>(i);
      // (hi_ij + hi_ji + Q_ij) error-free, then every low part.
      const double a = sh[ij], b = sh[ji];
      double s = a + b, bb = s - a, err = (a - (s - bb)) + (b - bb);
      const double q = Q[ij], s2 = s + q, bb2 = s2 - s;
      err += (s - (s2 - bb2)) + (q - bb2);
      R[ij] = s2 + (err + sl[ij] + sl[ji]);
    }
}

/// Σ_t α_t l_tᵀ X r_t per output, and Σ |α||l|ᵀ|X||r| (the magnitude the rounding scales with).
template <class H, class XT>
void variance_functionals(int n, int ny, const std::vector<VarianceTerm>& terms, const XT* X, std::vector<H>& var,
                          std::vector<H>* mag = nullptr) {
  var.assign(static_cast<size_t>(ny), H(0));
  if (mag != nullptr) mag->assign(static_cast<size_t>(ny), H(0));
  for (const VarianceTerm& t : terms) {
    H v = 0, m = 0;
    for (int i = 0; i < n; ++i) {
      const H li = H(t.l[static_cast<size_t>(i)]);
      if (li == H(0)) continue;
      H s = 0, sa = 0;
      for (int j = 0; j < n; ++j) {
        const H x = H(X[static_cast<size_t>(i * n + j)]) * H(t.r[static_cast<size_t>(j)]);
        s += x;
        sa += tabs(x);
      }
      v += li * s;
      m += tabs(li) * sa;
    }
    var[static_cast<size_t>(t.out)] += H(t.alpha) * v;
    if (mag != nullptr) (*mag)[static_cast<size_t>(t.out)] += tabs(H(t.alpha)) * m;
  }
}

/// Iterative refinement of X (in H) for M X + X Mᵀ + Q = 0 with corrections from the Schur form
/// `cs` of A (adjoint: M = Aᵀ). Per output (not skipped) sets var, err and ok when its correction
/// contracted below the tolerance. Returns the number of trusted outputs.
template <class H, class SL, class QT>
int refine_lyapunov(const SL& cs, bool adjoint, int n, const double* M, const QT* Q, std::vector<H>& X, int ny,
                    const std::vector<VarianceTerm>& terms, const std::vector<char>& skip, std::vector<H>& var,
                    std::vector<double>& err, std::vector<char>& ok, int max_iter = 8) {
  using CP = typename SL::Scalar;
  using CMat = typename SL::Mat;
  const H u = unit_roundoff<H>();
  std::vector<H> R, d, dprev(static_cast<size_t>(ny), H(std::numeric_limits<double>::infinity())), mag;
  // Every output starts refused with no value: a correction solve that fails (not finite) on the
  // first step leaves them so (a caller reads var, err and ok for every output whatever happened).
  var.assign(static_cast<size_t>(ny), H(std::numeric_limits<double>::quiet_NaN()));
  err.assign(static_cast<size_t>(ny), std::numeric_limits<double>::infinity());
  ok.assign(static_cast<size_t>(ny), 0);
  int trusted = 0;
  for (int o = 0; o < ny; ++o)
    if (skip[static_cast<size_t>(o)]) ok[static_cast<size_t>(o)] = 1, err[static_cast<size_t>(o)] = 0, ++trusted;
  CMat Rc(n, n), E(n, n);
  std::vector<H> Eh(static_cast<size_t>(n * n));
  for (int it = 0; it < max_iter; ++it) {
    lyapunov_residual<H>(n, M, Q, X.data(), R);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) Rc(i, j) = static_cast<CP>(-R[static_cast<size_t>(i * n + j)]);
    if (!cs.solve(Rc, E, adjoint)) break;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) Eh[static_cast<size_t>(i * n + j)] = H(E(i, j));
    variance_functionals<H>(n, ny, terms, Eh.data(), d);
    for (size_t k = 0; k < X.size(); ++k) X[k] -= Eh[k];
    variance_functionals<H>(n, ny, terms, X.data(), var, &mag);
    trusted = 0;
    for (int o = 0; o < ny; ++o) {
      const auto k = static_cast<size_t>(o);
      if (skip[k]) {  // white-noise outputs: not checked (ok and err set above)
        ++trusted;
        continue;
      }
      const H floor = H(4 * n * n + 8) * u * mag[k];
      const H dk = tabs(d[k]);
      const bool contracting = dk <= floor || (it > 0 && dk <= dprev[k] / 2);
      const H e = H(3) * dk + floor;
      if (contracting && variance_trusted(var[k], e)) {
        err[k] = static_cast<double>(e);
        ok[k] = 1;
        ++trusted;
      } else {
        ok[k] = 0;
        err[k] = std::numeric_limits<double>::infinity();
      }
      dprev[k] = dk;
    }
    if (trusted == ny) break;
  }
  return trusted;
}

/// The reason text of an unstable or marginal rightmost eigenvalue (format_complex's notation).
inline std::string marginal_reason(std::complex<double> rightmost, double tol, bool marginal) {
  if (!marginal) return "eigenvalue " + format_complex(rightmost) + " has Re >= 0";
  std::ostringstream os;
  os.precision(3);
  os << tol;
  return "eigenvalue " + format_complex(rightmost) + " has a real part zero to rounding (|Re| <= " + os.str() +
         "): an undamped mode, with no stationary response";
}

/// The stability verdict of the covariance method on A (row-major n×n): its real Schur form's
/// rightmost eigenvalue (stable: Re < 0), and whether that is within marginal_tolerance of the
/// axis. Simulation RMS refuses both the unstable and the marginal (stationary_spectrum).
struct StabilityVerdict {
  bool factored = false, stable = false, marginal = false;
  std::complex<double> rightmost{std::numeric_limits<double>::quiet_NaN(), 0.0};
  double tol = 0;
  std::string reason() const {
    return factored ? marginal_reason(rightmost, tol, marginal) : "the linearisation has no real Schur form";
  }
};

inline StabilityVerdict stability_verdict(const double* A, int n) {
  StabilityVerdict v;
  if (n == 0) {
    v.factored = v.stable = true;
    return v;
  }
  using Row = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  SchurLyapunov<double> s;
  if (!s.factor(Eigen::Map<const Row>(A, n, n))) return v;
  v.factored = true;
  v.rightmost = s.rightmost();
  v.tol = marginal_tolerance(n, s.tri.S.norm());
  v.stable = v.rightmost.real() < 0;
  v.marginal = !(std::fabs(v.rightmost.real()) > v.tol);
  return v;
}

/// The trusted solve of A X + X Aᵀ + G Gᵀ = 0 for the variances Σ α lᵀ X r of ny outputs.
template <int MaxN = Eigen::Dynamic>
struct TrustedLyapunov {
  using Mat = typename SchurLyapunov<double, MaxN>::Mat;
  int n = 0, ny = 0;
  /// 0: double solve, bounded by one long double residual correction; 1: refined with long double
  /// residuals; 2: refined with __float128 residuals and long double Schur corrections.
  int level = 0;
  bool factored = false;  ///< the Schur form exists
  bool stable = false;    ///< every eigenvalue of A has Re < 0 (from the Schur form)
  bool marginal = false;  ///< the rightmost |Re λ| ≤ marginal_tolerance (undamped, to rounding)
  double margin_tol = 0;  ///< marginal_tolerance(n, ‖A‖_F)
  std::complex<double> rightmost;
  SchurLyapunov<double, MaxN> schur;
  SchurLyapunov<long double> schur_ld;  ///< level 2's corrector
  bool have_ld = false;
  Mat P;                       ///< the solution (rounded to double when refined)
  std::vector<__float128> Pq;  ///< level > 0: the refined solution
  std::vector<double> var, err;
  std::vector<char> ok;        ///< per output: var within kVarianceTolerance (skipped outputs: 1)
  std::vector<double> Ad, Qd;  // row-major copies (the refinement's residuals)

  bool all_ok() const {
    for (char c : ok)
      if (!c) return false;
    return true;
  }

  /// Why run() returned false, for a message: "eigenvalue X has Re >= 0" or, for a marginal A,
  /// "eigenvalue X has a real part zero to rounding (|Re λ| ≤ tol: an undamped mode)".
  std::string unstable_reason() const { return marginal_reason(rightmost, margin_tol, marginal); }

  /// False when A has no Schur form or an eigenvalue with Re >= 0 (then `rightmost` names it,
  /// `marginal` says whether it is zero to rounding); otherwise var/err/ok are set for every output.
  template <class GM>
  bool run(const Mat& A, const GM& G, int ny_, const std::vector<VarianceTerm>& terms, const std::vector<char>& skip) {
    n = static_cast<int>(A.rows());
    ny = ny_;
    level = 0;
    have_ld = false;
    factored = schur.factor(A);
    stable = false;
    if (!factored) {
      rightmost = {std::numeric_limits<double>::quiet_NaN(), 0.0};
      return false;
    }
    rightmost = schur.rightmost();
    margin_tol = marginal_tolerance(n, schur.tri.S.norm());
    // Re < 0 is enough to try: a stable design whose slowest mode is within rounding of the axis
    // (a near-free body, k1 = 1e-16) is what the refinement ladder below is for; its outputs are
    // trusted or refused one by one. `marginal` names an undamped mode in the messages.
    stable = rightmost.real() < 0;
    marginal = !(std::fabs(rightmost.real()) > margin_tol);
    if (!stable) return false;
    Ad.resize(static_cast<size_t>(n * n));
    Qd.resize(static_cast<size_t>(n * n));
    const Eigen::MatrixXd Qm = G * G.transpose();
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        Ad[static_cast<size_t>(i * n + j)] = A(i, j);
        Qd[static_cast<size_t>(i * n + j)] = Qm(i, j);
      }
    var.assign(static_cast<size_t>(ny), 0.0);
    err.assign(static_cast<size_t>(ny), std::numeric_limits<double>::infinity());
    ok.assign(static_cast<size_t>(ny), 0);
    // Level 0: the double solve; its residual in long double; the correction in Schur coordinates.
    Mat Y;
    if (schur.solve_factored(G, P, &Y)) {
      std::vector<double> Pd(P.data(), P.data() + n * n), mag;
      variance_functionals<double>(n, ny, terms, Pd.data(), var, &mag);
      thread_local std::vector<double> R;
      lyapunov_residual_dd(n, Ad.data(), Qd.data(), P.data(), R);
      Mat W(n, n);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) W(i, j) = -R[static_cast<size_t>(i * n + j)];
      W = schur.U.transpose() * W * schur.U;
      W = 0.5 * (W + W.transpose()).eval();
      if (schur.solve_schur(W)) {
        // Ê = U W Uᵀ: ⟨l rᵀ, Ê⟩ = (Uᵀl)ᵀ W (Uᵀr), so the estimate needs no back transformation.
        const double rel = W.norm() / std::max(P.norm(), std::numeric_limits<double>::min());
        std::vector<double> d(static_cast<size_t>(ny), 0.0);
        Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MaxN, 1> lt, rt;
        for (const VarianceTerm& t : terms) {
          const Eigen::Map<const Eigen::VectorXd> l(t.l.data(), n), r(t.r.data(), n);
          lt = schur.U.transpose() * l;
          rt = schur.U.transpose() * r;
          d[static_cast<size_t>(t.out)] += t.alpha * lt.dot(W * rt);
        }
        const double u = unit_roundoff<double>();
        bool all = rel <= 1e-6;
        for (int o = 0; o < ny; ++o) {
          const auto k = static_cast<size_t>(o);
          if (skip[k]) {
            ok[k] = 1;
            err[k] = 0;
            continue;
          }
          // The bound is the uncorrected value's; the value returned has the correction applied
          // (var − d: second order in κ·u, so neighbouring designs get values smooth to far below
          // the bound, which finite differences and the optimiser's stopping tests see).
          err[k] = 3 * std::fabs(d[k]) + 3 * rel * mag[k] + (4 * n * n + 8) * u * mag[k];
          ok[k] = variance_trusted(var[k], err[k]) ? 1 : 0;
          var[k] -= d[k];
          all = all && ok[k];
        }
        if (all) return true;
      }
    }
    // Level 1: refinement from the double solution, long double residuals, double corrections.
    std::vector<long double> Xl(static_cast<size_t>(n * n), 0.0L);
    const bool have_p = P.rows() == n && P.allFinite();
    if (have_p)
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) Xl[static_cast<size_t>(i * n + j)] = P(i, j);
    std::vector<long double> vl;
    std::vector<double> e1;
    std::vector<char> ok1;
    const int t1 =
        refine_lyapunov<long double>(schur, false, n, Ad.data(), Qd.data(), Xl, ny, terms, skip, vl, e1, ok1);
    level = 1;
    take(vl, e1, ok1, Xl);
    if (t1 == ny) return true;
    // Level 2: a long double Schur form corrects a __float128 solution with __float128 residuals.
    SchurLyapunov<long double>& sl = schur_ld;
    Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic> Al(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) Al(i, j) = A(i, j);
    have_ld = sl.factor(Al);
    if (!have_ld) return true;
    std::vector<__float128> Xq(static_cast<size_t>(n * n));
    {
      typename SchurLyapunov<long double>::Mat Ql(n, n), X0(n, n);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) Ql(i, j) = Qd[static_cast<size_t>(i * n + j)];
      const bool solved = sl.solve(Ql, X0);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
          Xq[static_cast<size_t>(i * n + j)] =
              solved ? __float128(X0(i, j)) : __float128(Xl[static_cast<size_t>(i * n + j)]);
    }
    std::vector<__float128> vq;
    std::vector<double> e2;
    std::vector<char> ok2;
    const int t2 = refine_lyapunov<__float128>(sl, false, n, Ad.data(), Qd.data(), Xq, ny, terms, skip, vq, e2, ok2);
    if (t2 >= t1) {
      level = 2;
      take(vq, e2, ok2, Xq);
    }
    return true;
  }

  template <class H>
  void take(const std::vector<H>& v, const std::vector<double>& e, const std::vector<char>& k,
            const std::vector<H>& X) {
    for (int o = 0; o < ny; ++o) {
      var[static_cast<size_t>(o)] = static_cast<double>(v[static_cast<size_t>(o)]);
      err[static_cast<size_t>(o)] = e[static_cast<size_t>(o)];
      ok[static_cast<size_t>(o)] = k[static_cast<size_t>(o)];
      // Trusted in the wider type but not representable in double (overflow): refused.
      if (!std::isfinite(var[static_cast<size_t>(o)]))
        ok[static_cast<size_t>(o)] = 0, err[static_cast<size_t>(o)] = INFINITY;
    }
    Pq.resize(X.size());
    for (size_t i = 0; i < X.size(); ++i) Pq[i] = __float128(X[i]);
    P.resize(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) P(i, j) = static_cast<double>(X[static_cast<size_t>(i * n + j)]);
  }
};

/// A share's variances by the trusted Lyapunov solve: A P + P Aᵀ + G Gᵀ = 0, var_o = Σ α lᵀ P r
/// (TrustedLyapunov). ok[o] = 0 (with `why`) when an output's variance cannot be bounded to
/// kVarianceTolerance even after refinement; false (with `why`) when A has no stationary covariance.
/// Outputs with skip[o] are not computed. Every covariance route with numeric matrices uses it
/// (inputs.cpp, signals.cpp), so each has the same trust bound.
bool trusted_variances(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, int ny,
                       const std::vector<VarianceTerm>& terms, const std::vector<char>& skip, Eigen::VectorXd& var,
                       std::vector<char>& ok, std::string& why);

}  // namespace isd::sim::detail
