// sim/src/freq_harmonic_balance.cpp — the harmonic-balance frequency response (docs/frequency.md):
// the single-harmonic Galerkin residual of the nonlinear model and its Jacobian, Newton from the
// linear solution, and continuation along the frequency grid.
#include "freq_internal.hpp"

#include <algorithm>
#include <cmath>

namespace isd::sim::detail {

// ───────────────────────────── harmonic balance ─────────────────────────────
//
// x(t) = Re(X e^{jθ}), θ = ωt, X = Xr + j Xi (zero mean: the cubic spring is odd, so a symmetric
// excitation produces no DC term). The road q = A sin θ is Re(−jA e^{jθ}). Residual, the first
// Fourier coefficient of ẋ − f(x, u) sampled at θ_k = 2πk/N:
//   R(X) = jωX − (2/N) Σ_k f(x_k, u_k) e^{−jθ_k},  x_k = Xr cos θ_k − Xi sin θ_k.
// Real form, unknown z = [Xr; Xi]:
//   Re R = −ω Xi − (2/N) Σ f_k cos θ_k,   Im R = ω Xr + (2/N) Σ f_k sin θ_k,
// and with J_k = ∂f/∂x at sample k:
//   ∂ReR/∂Xr = −(2/N) Σ J_k cos²θ_k        ∂ReR/∂Xi = −ωI + (2/N) Σ J_k cos θ_k sin θ_k
//   ∂ImR/∂Xr =  ωI + (2/N) Σ J_k sin θ_k cos θ_k   ∂ImR/∂Xi = −(2/N) Σ J_k sin²θ_k.
// For f = Ax + Bu this is exactly the real form of (jωI − A) X = B U: the linear solution.
class HarmonicBalance {
 public:
  HarmonicBalance(const Model& model, const Prepared& prep, double amplitude, int samples)
      : m_(model.raw()), prep_(prep), n_(model.n_states()), ny_(model.n_outputs()), N_(samples), amp_(amplitude) {
    cos_.resize(N_);
    sin_.resize(N_);
    for (int k = 0; k < N_; ++k) {
      cos_[k] = std::cos(kTwoPi * k / N_);
      sin_[k] = std::sin(kTwoPi * k / N_);
    }
    x_.resize(n_);
    f_.resize(n_);
    y_.resize(std::max(ny_, 1));
    jac_.resize(static_cast<size_t>(n_) * n_);
  }

  int size() const { return 2 * n_; }

  /// Residual at z for ω; with jac != nullptr also its Jacobian (2n × 2n).
  void residual(double omega, const Eigen::VectorXd& z, Eigen::VectorXd& r, Eigen::MatrixXd* jac) {
    const int n = n_;
    r.setZero(2 * n);
    if (jac != nullptr) jac->setZero(2 * n, 2 * n);
    const double w = 2.0 / N_;
    for (int k = 0; k < N_; ++k) {
      const double c = cos_[k], s = sin_[k];
      for (int i = 0; i < n; ++i) x_[i] = z(i) * c - z(n + i) * s;
      const double u[ISD_N_INPUTS] = {amp_ * s, amp_ * omega * c, -amp_ * omega * omega * s};
      m_.rhs(prep_.cache.data(), x_.data(), u, f_.data());
      for (int i = 0; i < n; ++i) {
        r(i) -= w * f_[i] * c;
        r(n + i) += w * f_[i] * s;
      }
      if (jac != nullptr) {
        m_.jac_x(prep_.p.data(), prep_.cache.data(), x_.data(), u, jac_.data());
        const double cc = w * c * c, cs = w * c * s, ss = w * s * s;
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) {
            const double a = jac_[i * n + j];
            (*jac)(i, j) -= a * cc;
            (*jac)(i, n + j) += a * cs;
            (*jac)(n + i, j) += a * cs;
            (*jac)(n + i, n + j) -= a * ss;
          }
      }
    }
    for (int i = 0; i < n; ++i) {
      r(i) -= omega * z(n + i);
      r(n + i) += omega * z(i);
      if (jac != nullptr) {
        (*jac)(i, n + i) -= omega;
        (*jac)(n + i, i) += omega;
      }
    }
  }

  /// Damped Newton from z (overwritten with the solution). Step acceptance is Deuflhard's natural
  /// monotonicity test — the simplified Newton correction J(z)⁻¹R(z + λΔ) must shrink — which is
  /// affine invariant, so the very different scales of the residual rows (m/s, m/s², …) do not
  /// matter; step sizes are measured in `scale` (per-state amplitude of the linear solution).
  bool newton(double omega, Eigen::VectorXd& z, const Eigen::VectorXd& scale) {
    constexpr int kMaxIterations = 60;
    constexpr double kTolerance = 1e-11;
    constexpr double kMinDamping = 1.0 / 1024;
    const int m = size();
    Eigen::VectorXd r(m), rt(m), zt(m);
    Eigen::MatrixXd jac(m, m);
    auto wnorm = [&](const Eigen::VectorXd& v) { return v.cwiseQuotient(scale).norm() / std::sqrt(double(m)); };
    double damping = 1.0;
    for (int it = 0; it < kMaxIterations; ++it) {
      residual(omega, z, r, &jac);
      if (!r.allFinite() || !jac.allFinite()) return false;
      const Eigen::PartialPivLU<Eigen::MatrixXd> lu(jac);
      const Eigen::VectorXd dz = -lu.solve(r);
      if (!dz.allFinite()) return false;
      const double nd = wnorm(dz);
      if (nd <= kTolerance) {
        z += dz;
        return true;
      }
      // Start from a larger step than last time (trust grows back after a damped phase).
      damping = std::min(1.0, damping * 4.0);
      for (;;) {
        zt = z + damping * dz;
        residual(omega, zt, rt, nullptr);
        if (rt.allFinite()) {
          const Eigen::VectorXd dbar = -lu.solve(rt);
          const double nbar = wnorm(dbar);
          if (std::isfinite(nbar) && nbar <= (1.0 - damping / 4.0) * nd) {
            z = zt;
            if (damping == 1.0 && nbar <= kTolerance) {
              z += dbar;
              return true;
            }
            break;
          }
        }
        damping *= 0.5;
        if (damping < kMinDamping) return false;
      }
    }
    return false;
  }

  /// First harmonic of every output at the solution z, divided by the road amplitude.
  void output_magnitudes(double omega, const Eigen::VectorXd& z, std::vector<double>& mag) {
    const int n = n_;
    std::vector<double> re(ny_, 0.0), im(ny_, 0.0);
    for (int k = 0; k < N_; ++k) {
      const double c = cos_[k], s = sin_[k];
      for (int i = 0; i < n; ++i) x_[i] = z(i) * c - z(n + i) * s;
      const double u[ISD_N_INPUTS] = {amp_ * s, amp_ * omega * c, -amp_ * omega * omega * s};
      m_.outputs(prep_.cache.data(), x_.data(), u, y_.data());
      for (int o = 0; o < ny_; ++o) {
        re[o] += y_[o] * c;
        im[o] -= y_[o] * s;
      }
    }
    mag.resize(ny_);
    for (int o = 0; o < ny_; ++o) mag[o] = std::hypot(re[o], im[o]) * (2.0 / N_) / amp_;
  }

 private:
  const isd_model& m_;
  const Prepared& prep_;
  int n_, ny_, N_;
  double amp_;
  std::vector<double> cos_, sin_, x_, f_, y_, jac_;
};

FreqResult run_harmonic_balance(const Model& model, const Prepared& prep, const Linearisation& lin,
                                const Spectrum& spec, const std::vector<double>& f_hz, const FreqOptions& opt,
                                FreqResult r) {
  const int n = lin.n, ny = lin.ny;
  HessenbergSolver lsolve(lin);
  HarmonicBalance hb(model, prep, opt.amplitude_m, opt.harmonic_samples);
  std::vector<cd> xl(n);
  std::vector<double> mag;
  std::vector<std::string> failures;

  // Linear solution for q = A sin ωt = Re(−jA e^{jωt}), in the real form [Xr; Xi], and the
  // per-state scales for Newton's step norm.
  auto linear_start = [&](double omega, Eigen::VectorXd& z, Eigen::VectorXd& scale) {
    lsolve.solve(omega, xl.data(), nullptr);
    z.resize(2 * n);
    scale.resize(2 * n);
    double big = 0.0;
    for (int i = 0; i < n; ++i) {
      const cd x = cd(0.0, -opt.amplitude_m) * xl[i];
      z(i) = x.real();
      z(n + i) = x.imag();
      big = std::max(big, std::abs(x));
    }
    const double floor = std::max(1e-9 * big, 1e-300);
    for (int i = 0; i < n; ++i) scale(i) = scale(n + i) = std::max(std::abs(xl[i]) * opt.amplitude_m, floor);
    return std::isfinite(big);
  };

  // A quarter of the slowest mode's |λ|: below every resonance, where the orbit is nearly linear.
  const double omega_low = 0.25 * spec.min_abs;
  Eigen::VectorXd z_prev, z, z_lin, scale;
  double omega_prev = 0.0;
  bool have_prev = false;
  for (size_t i = 0; i < f_hz.size(); ++i) {
    const double omega = kTwoPi * f_hz[i];
    bool ok = linear_start(omega, z_lin, scale);
    bool solved = false;
    if (ok && have_prev) {
      // Continuation: from the previous frequency's solution, in 1, 4 or 16 sub-steps, so that a
      // coarse grid still follows the branch the sweep is on.
      for (int sub : {1, 4, 16}) {
        z = z_prev;
        bool all = true;
        for (int s = 1; s <= sub && all; ++s) all = hb.newton(omega_prev + (omega - omega_prev) * s / sub, z, scale);
        if (all) {
          solved = true;
          break;
        }
      }
    }
    if (ok && !solved) {
      z = z_lin;
      solved = hb.newton(omega, z, scale);
    }
    if (ok && !solved && omega_low < omega) {
      // Cold start far from the linear response (a strongly bent resonance whose only orbit is the
      // large one): continue upward in frequency from well below the first mode, where the linear
      // start is good, with adaptively shortened steps — the sweep a test rig would run.
      Eigen::VectorXd scale_low;
      linear_start(omega_low, z, scale_low);
      solved = hb.newton(omega_low, z, scale_low);
      double w = omega_low, ratio = std::pow(omega / omega_low, 1.0 / 32.0);
      while (solved && w < omega) {
        const double w_next = std::min(omega, w * ratio);
        Eigen::VectorXd z_try = z;
        if (hb.newton(w_next, z_try, scale)) {
          z = z_try;
          w = w_next;
        } else {
          ratio = std::sqrt(ratio);
          solved = ratio > 1.0 + 1e-4;
        }
      }
      linear_start(omega, z_lin, scale);  // restore this frequency's scales
    }
    if (solved) {
      hb.output_magnitudes(omega, z, mag);
      solved = std::all_of(mag.begin(), mag.end(), [](double v) { return std::isfinite(v); });
    }
    if (solved) {
      for (int o = 0; o < ny; ++o) r.magnitude[o][i] = mag[o];
      z_prev = z;
      omega_prev = omega;
      have_prev = true;
    } else {
      for (int o = 0; o < ny; ++o) r.magnitude[o][i] = kNaN;
      failures.push_back("Newton did not converge at f = " + fmt(f_hz[i]) + " Hz");
      have_prev = false;
    }
  }
  report_failures(r, failures, Status::Diverged);
  return r;
}

}  // namespace isd::sim::detail
