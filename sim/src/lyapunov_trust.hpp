// Private to isd_sim: how the covariance method decides that a variance can be trusted
// (docs/analysis.md, "How isd decides that a number can be trusted").
//
// The Lyapunov equation A P + P Aᵀ + b bᵀ = 0 is solved as the packed symmetric Kronecker system
// M x = r (lyapunov.hpp). Gaussian elimination with partial pivoting is backward stable
// componentwise: the computed x solves (P M + ΔM) x = P r with |ΔM| ≤ γ_N |L||U| (Wilkinson), so
// the error of x is δx = −M⁻¹ ρ with |ρ| ≤ γ_N Pᵀ|L||U||x| (+ the rounding of r itself). An output's
// variance is var_o = g_oᵀ x with g_o the packed c_oᵀ c_o (off-diagonal entries counted twice), so
//   |δvar_o| = |(M⁻ᵀ g_o)ᵀ ρ| ≤ Σ_k |z_k| |ρ_k|,   z = M⁻ᵀ g_o,
// one transposed solve per output with the factors already at hand. The bound sees cancellation:
// a near-marginal mode that o does not observe makes x huge, but z (the packed observability
// Gramian of o) does not weight that direction, so such an output stays trusted. z is itself
// computed; it is accurate to a few digits only while κ₁(M)·u is small, which Hager's estimate of
// ‖M⁻¹‖₁ (Higham's LAPACK xLACON, a few more solves) checks. Everything here is a template on the
// scalar type so that the same elimination reruns in long double and __float128 when double's
// bound is too wide (solve_trusted()).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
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

/// A factorised packed Kronecker operator P M = L U (row-major N×N: multipliers below the
/// diagonal, U on and above; piv[c] is the row swapped with c at step c), as lyapunov() keeps it.
template <class T>
struct KronView {
  int N = 0;
  const T* LU = nullptr;
  const int* piv = nullptr;

  /// M x = r in place.
  void solve(T* r) const {
    for (int c = 0; c < N; ++c)
      if (piv[c] != c) std::swap(r[c], r[piv[c]]);
    for (int c = 0; c < N; ++c)
      for (int k = c + 1; k < N; ++k) r[k] -= LU[k * N + c] * r[c];
    for (int c = N - 1; c >= 0; --c) {
      T acc = r[c];
      for (int k = c + 1; k < N; ++k) acc -= LU[c * N + k] * r[k];
      r[c] = acc / LU[c * N + c];
    }
  }
  /// Mᵀ y = r in place: Mᵀ = Uᵀ Lᵀ P.
  void solve_t(T* r) const {
    for (int c = 0; c < N; ++c) {
      T acc = r[c];
      for (int k = 0; k < c; ++k) acc -= LU[k * N + c] * r[k];
      r[c] = acc / LU[c * N + c];
    }
    for (int c = N - 1; c >= 0; --c)
      for (int k = c + 1; k < N; ++k) r[c] -= LU[k * N + c] * r[k];
    for (int c = N - 1; c >= 0; --c)
      if (piv[c] != c) std::swap(r[c], r[piv[c]]);
  }
  /// Pᵀ |L||U| |x| (the componentwise backward-error weight, in the rows of M).
  void lu_abs(const T* x, T* out) const {
    std::vector<T> w(static_cast<size_t>(N));
    for (int i = 0; i < N; ++i) {
      T acc = 0;
      for (int k = i; k < N; ++k) acc += tabs(LU[i * N + k]) * tabs(x[k]);
      w[static_cast<size_t>(i)] = acc;
    }
    for (int i = 0; i < N; ++i) {
      T acc = w[static_cast<size_t>(i)];
      for (int k = 0; k < i; ++k) acc += tabs(LU[i * N + k]) * w[static_cast<size_t>(k)];
      out[i] = acc;
    }
    for (int c = N - 1; c >= 0; --c)
      if (piv[c] != c) std::swap(out[c], out[piv[c]]);
  }
  /// Hager's estimate (a lower bound, in practice within a factor of 3) of ‖M⁻¹‖₁.
  T inverse_norm1() const {
    std::vector<T> x(static_cast<size_t>(N), T(1) / T(N)), y(static_cast<size_t>(N));
    T est = 0;
    int last = -1;
    for (int it = 0; it < 5; ++it) {
      y = x;
      solve(y.data());
      T norm = 0;
      for (const T& v : y) norm += tabs(v);
      if (!(norm > est) && it > 0) break;
      est = norm;
      for (int i = 0; i < N; ++i) y[static_cast<size_t>(i)] = y[static_cast<size_t>(i)] < 0 ? T(-1) : T(1);
      solve_t(y.data());
      int j = 0;
      T zx = 0;
      for (int i = 0; i < N; ++i) {
        zx += y[static_cast<size_t>(i)] * x[static_cast<size_t>(i)];
        if (tabs(y[static_cast<size_t>(i)]) > tabs(y[static_cast<size_t>(j)])) j = i;
      }
      if (tabs(y[static_cast<size_t>(j)]) <= zx || j == last) break;
      std::fill(x.begin(), x.end(), T(0));
      x[static_cast<size_t>(j)] = 1;
      last = j;
    }
    return est;
  }
};

/// Per-output variance and its error bound from a solved Lyapunov equation in precision T.
/// A (m×m), b (m), C (ny×m) row-major; P (m×m) the computed solution; F its factorised operator.
/// var[o] is c_o P c_oᵀ in T; err[o] bounds |var[o] − exact| for the given A, b, C (infinite when
/// the operator is too ill-conditioned for the bound itself to be computed). Outputs with skip[o]
/// are not checked (err 0).
template <class T>
void variance_errors(int m, const T* A, const T* b, const T* C, int ny, const T* P, const KronView<T>& F,
                     const std::vector<char>& skip, std::vector<T>& var, std::vector<T>& err, T& kappa) {
  (void)A;
  const int N = F.N;
  const T u = unit_roundoff<T>();
  std::vector<T> x(static_cast<size_t>(N)), rho(static_cast<size_t>(N)), z(static_cast<size_t>(N));
  for (int i = 0, k = 0; i < m; ++i)
    for (int j = i; j < m; ++j, ++k) x[static_cast<size_t>(k)] = P[i * m + j];
  F.lu_abs(x.data(), rho.data());
  const T gamma = T(2 * N + 4) * u;  // γ_N with room for the two right-hand sides' forming
  for (int i = 0, k = 0; i < m; ++i)
    for (int j = i; j < m; ++j, ++k)
      rho[static_cast<size_t>(k)] = gamma * rho[static_cast<size_t>(k)] + u * tabs(b[i] * b[j]);
  // ‖M‖₁ ≤ ‖|L||U|‖₁ and Hager's ‖M⁻¹‖₁: κ₁ decides whether z (and the bound) means anything.
  std::vector<T> lsum(static_cast<size_t>(N), T(0));
  for (int k = 0; k < N; ++k) {
    T s = 1;
    for (int i = k + 1; i < N; ++i) s += tabs(F.LU[i * N + k]);
    lsum[static_cast<size_t>(k)] = s;
  }
  T normM = 0;
  for (int j = 0; j < N; ++j) {
    T s = 0;
    for (int k = 0; k <= j; ++k) s += lsum[static_cast<size_t>(k)] * tabs(F.LU[k * N + j]);
    normM = std::max(normM, s);
  }
  kappa = normM * F.inverse_norm1();
  const bool bound_meaningful = T(3) * kappa * T(N) * u < T(1) / T(100);
  var.assign(static_cast<size_t>(ny), T(0));
  err.assign(static_cast<size_t>(ny), T(0));
  for (int o = 0; o < ny; ++o) {
    const T* c = C + o * m;
    T v = 0, mag = 0;
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) {
        v += c[i] * P[i * m + j] * c[j];
        mag += tabs(c[i]) * tabs(P[i * m + j]) * tabs(c[j]);
      }
    var[static_cast<size_t>(o)] = v;
    if (skip[static_cast<size_t>(o)]) continue;
    if (!bound_meaningful) {
      err[static_cast<size_t>(o)] = T(std::numeric_limits<double>::infinity());
      continue;
    }
    for (int i = 0, k = 0; i < m; ++i)
      for (int j = i; j < m; ++j, ++k) z[static_cast<size_t>(k)] = (i == j ? T(1) : T(2)) * c[i] * c[j];
    F.solve_t(z.data());
    T e = 0;
    for (int k = 0; k < N; ++k) e += tabs(z[static_cast<size_t>(k)]) * rho[static_cast<size_t>(k)];
    // ×3: z is computed (κu < 1e-2 keeps it within a few per cent) and Hager may underestimate.
    err[static_cast<size_t>(o)] = T(3) * e + T(m * m + 2) * u * mag;
  }
}

/// Whether a variance with this bound is trusted: relative error within kVarianceTolerance, or an
/// exact zero (an output the state never reaches).
template <class T>
inline bool variance_trusted(T var, T err) {
  if (!(err == err) || err == T(std::numeric_limits<double>::infinity())) return false;
  if (var == 0 && err == 0) return true;
  return var > 0 && err <= T(kVarianceTolerance) * var;
}

/// The Lyapunov equation in precision T, from scratch (build, factorise, solve for P and the
/// certificate X with A X + X Aᵀ + I = 0), then the per-output variances and error bounds.
template <class T>
struct PreciseLyapunov {
  int m = 0, N = 0;
  std::vector<T> LU;
  std::vector<int> piv;
  std::vector<T> P, A, b, C;
  int ny = 0;
  bool stable = false;  ///< X positive definite (Cholesky in T)
  std::vector<T> var, err;
  T kappa = 0;

  KronView<T> view() const { return KronView<T>{N, LU.data(), piv.data()}; }

  /// False when the operator is singular in T.
  bool run(int m_, const double* Ad, const double* bd, int ny_, const double* Cd, const std::vector<char>& skip) {
    m = m_;
    ny = ny_;
    N = m * (m + 1) / 2;
    A.assign(Ad, Ad + m * m);
    b.assign(bd, bd + m);
    C.assign(Cd, Cd + ny * m);
    auto idx = [this](int i, int j) {
      if (i > j) std::swap(i, j);
      return i * m - i * (i - 1) / 2 + (j - i);
    };
    const int W = N + 2;
    std::vector<T> M(static_cast<size_t>(N * W), T(0));
    for (int i = 0; i < m; ++i)
      for (int j = i; j < m; ++j) {
        T* row = M.data() + idx(i, j) * W;
        for (int k = 0; k < m; ++k) {
          row[idx(k, j)] += A[static_cast<size_t>(i * m + k)];
          row[idx(i, k)] += A[static_cast<size_t>(j * m + k)];
        }
        row[N] = -b[static_cast<size_t>(i)] * b[static_cast<size_t>(j)];
        row[N + 1] = i == j ? T(-1) : T(0);
      }
    piv.assign(static_cast<size_t>(N), 0);
    for (int c = 0; c < N; ++c) {
      int p = c;
      for (int r = c + 1; r < N; ++r)
        if (tabs(M[static_cast<size_t>(r * W + c)]) > tabs(M[static_cast<size_t>(p * W + c)])) p = r;
      if (!(tabs(M[static_cast<size_t>(p * W + c)]) > T(0))) return false;
      piv[static_cast<size_t>(c)] = p;
      if (p != c)
        for (int k = 0; k < W; ++k) std::swap(M[static_cast<size_t>(c * W + k)], M[static_cast<size_t>(p * W + k)]);
      for (int r = c + 1; r < N; ++r) {
        const T f = M[static_cast<size_t>(r * W + c)] / M[static_cast<size_t>(c * W + c)];
        M[static_cast<size_t>(r * W + c)] = f;
        if (f == T(0)) continue;
        for (int k = c + 1; k < W; ++k) M[static_cast<size_t>(r * W + k)] -= f * M[static_cast<size_t>(c * W + k)];
      }
    }
    LU.resize(static_cast<size_t>(N * N));
    for (int r = 0; r < N; ++r)
      for (int k = 0; k < N; ++k) LU[static_cast<size_t>(r * N + k)] = M[static_cast<size_t>(r * W + k)];
    std::vector<T> s0(static_cast<size_t>(N)), s1(static_cast<size_t>(N));
    for (int c = N - 1; c >= 0; --c) {
      T a0 = M[static_cast<size_t>(c * W + N)], a1 = M[static_cast<size_t>(c * W + N + 1)];
      for (int k = c + 1; k < N; ++k) {
        a0 -= LU[static_cast<size_t>(c * N + k)] * s0[static_cast<size_t>(k)];
        a1 -= LU[static_cast<size_t>(c * N + k)] * s1[static_cast<size_t>(k)];
      }
      s0[static_cast<size_t>(c)] = a0 / LU[static_cast<size_t>(c * N + c)];
      s1[static_cast<size_t>(c)] = a1 / LU[static_cast<size_t>(c * N + c)];
    }
    P.assign(static_cast<size_t>(m * m), T(0));
    std::vector<T> X(static_cast<size_t>(m * m));
    for (int i = 0; i < m; ++i)
      for (int j = i; j < m; ++j) {
        P[static_cast<size_t>(i * m + j)] = P[static_cast<size_t>(j * m + i)] = s0[static_cast<size_t>(idx(i, j))];
        X[static_cast<size_t>(i * m + j)] = X[static_cast<size_t>(j * m + i)] = s1[static_cast<size_t>(idx(i, j))];
      }
    stable = cholesky_ok(X);
    variance_errors<T>(m, A.data(), b.data(), C.data(), ny, P.data(), view(), skip, var, err, kappa);
    return true;
  }

  /// In-place Cholesky of a symmetric m×m matrix: true iff it is (numerically) positive definite.
  bool cholesky_ok(std::vector<T> X) const {
    for (int j = 0; j < m; ++j) {
      T d = X[static_cast<size_t>(j * m + j)];
      for (int k = 0; k < j; ++k) d -= X[static_cast<size_t>(j * m + k)] * X[static_cast<size_t>(j * m + k)];
      if (!(d > T(0))) return false;
      // sqrt by Newton from double's guess (only + − × ÷ are needed for __float128)
      T g = static_cast<T>(std::sqrt(static_cast<double>(d)));
      for (int it = 0; it < 4; ++it) g = (g + d / g) / 2;
      const T s = g;
      X[static_cast<size_t>(j * m + j)] = s;
      for (int i = j + 1; i < m; ++i) {
        T v = X[static_cast<size_t>(i * m + j)];
        for (int k = 0; k < j; ++k) v -= X[static_cast<size_t>(i * m + k)] * X[static_cast<size_t>(j * m + k)];
        X[static_cast<size_t>(i * m + j)] = v / s;
      }
    }
    return true;
  }

  /// The derivatives of the variances along a change (dA, db, dC) of the augmented system
  /// (row-major m×m, m, ny×m), all in T from the trusted P: A dP + dP Aᵀ + dA P + P dAᵀ + db bᵀ +
  /// b dbᵀ = 0, d var_o = 2 dc_o P c_oᵀ + c_o dP c_oᵀ.
  void dvar(const double* dAd, const double* dbd, const double* dCd, double* out) const {
    std::vector<T> dA(dAd, dAd + m * m), db(dbd, dbd + m), DP(static_cast<size_t>(m * m)), r(static_cast<size_t>(N));
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) {
        T acc = 0;
        for (int l = 0; l < m; ++l) acc += dA[static_cast<size_t>(i * m + l)] * P[static_cast<size_t>(l * m + j)];
        DP[static_cast<size_t>(i * m + j)] = acc;
      }
    for (int i = 0, q = 0; i < m; ++i)
      for (int j = i; j < m; ++j, ++q)
        r[static_cast<size_t>(q)] = -(DP[static_cast<size_t>(i * m + j)] + DP[static_cast<size_t>(j * m + i)] +
                                      db[static_cast<size_t>(i)] * b[static_cast<size_t>(j)] +
                                      b[static_cast<size_t>(i)] * db[static_cast<size_t>(j)]);
    view().solve(r.data());
    for (int o = 0; o < ny; ++o) {
      const T* c = C.data() + o * m;
      T acc = 0;
      for (int i = 0; i < m; ++i) {
        T pc = 0;
        for (int j = 0; j < m; ++j) pc += P[static_cast<size_t>(i * m + j)] * c[j];
        acc += T(2) * T(dCd[o * m + i]) * pc;
      }
      for (int i = 0, q = 0; i < m; ++i)
        for (int j = i; j < m; ++j, ++q) acc += (i == j ? T(1) : T(2)) * c[i] * c[j] * r[static_cast<size_t>(q)];
      out[o] = static_cast<double>(acc);
    }
  }
};

}  // namespace isd::sim::detail
