// sim/src/freq_internal.hpp — what the three frequency-response methods share (private to sim/):
// the model's linearisation, the Hessenberg solver of (jωI − A) X = B(jω), the spectrum that decides
// whether a steady state exists and how long to settle, and the failure summary. freq.cpp holds the
// public entry points and the linear method; freq_harmonic_balance.cpp and freq_sine_dwell.cpp the
// two nonlinear methods (docs/frequency.md).
#pragma once

#include "isd/sim/freq.h"

// GCC 12 with -march=native (AVX-512) warns "‘__Y’ may be used uninitialized" inside its own
// avx512fintrin.h for every Eigen kernel (the intrinsics' deliberate _mm512_undefined_*): a known
// false positive, silenced here so that the ci preset's -Werror sees only real warnings.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <Eigen/Dense>

#include <complex>
#include <limits>
#include <string>
#include <vector>

namespace isd::sim::detail {

using cd = std::complex<double>;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Compact "%.6g" text of a number, for messages.
std::string fmt(double v);

// The model's linearisation about x = 0, u = 0. B and D hold one column per road derivative
// (q, q̇, q̈), so B(jω) = B0 + jω B1 − ω² B2 for the road q = Re(Q e^{jωt}).
struct Linearisation {
  int n = 0;
  int ny = 0;
  RowMatrix A, B, C, D;
};

Linearisation linearise(const Model& model, const Prepared& prep);

// Solves (jωI − A) X = B(jω) for many ω. A = Q H Qᵀ once (Hessenberg), so each solve is an
// elimination of a Hessenberg matrix with adjacent-row pivoting: O(n²) instead of O(n³), and no
// allocation per frequency.
class HessenbergSolver {
  // 1/a without the library's overflow-guarded complex division (a call to __divdc3 per use): the
  // pivots here are O(|A| + ω), far from overflow; a zero pivot still gives inf / NaN.
  static cd inverse(cd a) {
    const double d = 1.0 / (a.real() * a.real() + a.imag() * a.imag());
    return {a.real() * d, -a.imag() * d};
  }
  // a·b likewise without the NaN-recovery path of std::complex's operator* (C99 Annex G).
  static cd mul(cd a, cd b) {
    return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
  }

 public:
  explicit HessenbergSolver(const Linearisation& lin) : n_(lin.n), ny_(lin.ny) {
    if (n_ > 0) {
      Eigen::MatrixXd a = lin.A;
      Eigen::HessenbergDecomposition<Eigen::MatrixXd> hess(a);
      const Eigen::MatrixXd h = hess.matrixH();
      const Eigen::MatrixXd q = hess.matrixQ();
      h_ = h;
      q_ = q;
      qtb_ = q.transpose() * Eigen::MatrixXd(lin.B);
      cq_ = Eigen::MatrixXd(lin.C) * q;
    } else {
      cq_ = RowMatrix::Zero(ny_, 0);
    }
    d_ = lin.D;
    m_.assign(static_cast<size_t>(n_) * n_, cd{});
    b_.assign(n_, cd{});
    z_.assign(n_, cd{});
  }

  /// Response per unit road displacement amplitude Q = 1 at ω: states X (n, may be null) and
  /// outputs Y (ny, may be null). A zero pivot (jω an eigenvalue of A) yields non-finite values.
  void solve(double omega, cd* state, cd* out) {
    const int n = n_;
    const cd jw(0.0, omega);
    const double w2 = omega * omega;
    for (int i = 0; i < n; ++i) {
      for (int j = std::max(0, i - 1); j < n; ++j) m_[i * n + j] = cd(-h_(i, j), 0.0);
      m_[i * n + i] += jw;
      b_[i] = cd(qtb_(i, 0) - w2 * qtb_(i, 2), omega * qtb_(i, 1));
    }
    for (int k = 0; k + 1 < n; ++k) {
      cd* rk = &m_[k * n];
      cd* rk1 = &m_[(k + 1) * n];
      if (std::norm(rk1[k]) > std::norm(rk[k])) {
        for (int j = k; j < n; ++j) std::swap(rk[j], rk1[j]);
        std::swap(b_[k], b_[k + 1]);
      }
      if (rk[k] == cd{}) continue;  // column already zero below the diagonal
      const cd l = mul(rk1[k], inverse(rk[k]));
      for (int j = k + 1; j < n; ++j) rk1[j] -= mul(l, rk[j]);
      b_[k + 1] -= mul(l, b_[k]);
    }
    for (int i = n - 1; i >= 0; --i) {
      cd s = b_[i];
      for (int j = i + 1; j < n; ++j) s -= mul(m_[i * n + j], z_[j]);
      z_[i] = mul(s, inverse(m_[i * n + i]));
    }
    if (out != nullptr) {
      for (int o = 0; o < ny_; ++o) {
        cd s(d_(o, 0) - w2 * d_(o, 2), omega * d_(o, 1));
        for (int j = 0; j < n; ++j) s += cq_(o, j) * z_[j];
        out[o] = s;
      }
    }
    if (state != nullptr) {
      for (int i = 0; i < n; ++i) {
        cd s{};
        for (int j = 0; j < n; ++j) s += q_(i, j) * z_[j];
        state[i] = s;
      }
    }
  }

 private:
  int n_, ny_;
  RowMatrix h_, q_, qtb_, cq_, d_;
  std::vector<cd> m_, b_, z_;
};

struct Spectrum {
  double max_real = -std::numeric_limits<double>::infinity();
  cd rightmost{};
  double slowest_decay = std::numeric_limits<double>::infinity();  // min −Re λ, 1/s
  double max_abs = 0.0;                                            // max |λ|, 1/s
  double min_abs = std::numeric_limits<double>::infinity();        // min |λ|, 1/s
};

/// The eigenvalues of lin.A, summarised.
Spectrum spectrum(const Linearisation& lin);

// Summarises the frequencies at which a nonlinear method failed: the status is not Ok, the
// magnitudes there are NaN, and the message names them.
void report_failures(FreqResult& r, const std::vector<std::string>& failures, Status status);

/// Harmonic balance over f_hz (freq_harmonic_balance.cpp); r has the method, frequencies and
/// zeroed magnitudes, and comes back filled.
FreqResult run_harmonic_balance(const Model& model, const Prepared& prep, const Linearisation& lin,
                                const Spectrum& spec, const std::vector<double>& f_hz, const FreqOptions& opt,
                                FreqResult r);
/// Sine dwell over f_hz (freq_sine_dwell.cpp), r as for run_harmonic_balance.
FreqResult run_sine_dwell(const Model& model, const Prepared& prep, const Linearisation& lin, const Spectrum& spec,
                          const std::vector<double>& f_hz, const FreqOptions& opt, FreqResult r);

}  // namespace isd::sim::detail
