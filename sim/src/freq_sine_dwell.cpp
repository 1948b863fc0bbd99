// sim/src/freq_sine_dwell.cpp — the sine-dwell frequency response (docs/frequency.md): RK4 simulation
// of the nonlinear model to steady state at each frequency, then the first harmonic of each output
// by projection onto sin and cos over whole periods.
#include "freq_internal.hpp"

#include <algorithm>
#include <cmath>

namespace isd::sim::detail {

// ───────────────────────────── sine dwell ─────────────────────────────

constexpr double kDwellDecayTimeConstants = 10.0;  // settle for 10 time constants of the slowest pole
constexpr int kDwellMinSettlePeriods = 3;
constexpr int kDwellMaxSettlePeriods = 5000;
constexpr double kDwellMaxStepTimesLambda = 0.5;  // h·|λ|max: RK4 accurate for the fastest mode
constexpr double kDwellBlowup = 1e6;              // |state| above this counts as divergence

FreqResult run_sine_dwell(const Model& model, const Prepared& prep, const Linearisation& lin, const Spectrum& spec,
                          const std::vector<double>& f_hz, const FreqOptions& opt, FreqResult r) {
  const isd_model& m = model.raw();
  const int n = lin.n, ny = lin.ny;
  const double amp = opt.amplitude_m;
  HessenbergSolver lsolve(lin);
  std::vector<cd> xl(n);
  std::vector<double> x(n), k1(n), k2(n), k3(n), k4(n), xt(n), y(std::max(ny, 1));
  std::vector<double> sre, sim_;
  std::vector<double> half_sin, half_cos;
  std::vector<std::string> failures;
  const double* cache = prep.cache.data();
  std::vector<double> lin_start(n), prev_offset(n, 0.0);
  bool have_prev = false;

  for (size_t fi = 0; fi < f_hz.size(); ++fi) {
    const double f = f_hz[fi];
    const double omega = kTwoPi * f;
    const double period = 1.0 / f;
    // Integer steps per period keep the projection over whole periods exact (rectangle rule on a
    // periodic integrand), and the step is small enough for the fastest mode.
    const int steps = static_cast<int>(
        std::max<double>(opt.steps_per_period, std::ceil(period * spec.max_abs / kDwellMaxStepTimesLambda)));
    const double h = period / steps;
    int settle = opt.dwell_settle_periods;
    if (settle == 0) {
      const double t_settle = kDwellDecayTimeConstants / std::max(spec.slowest_decay, 1e-12);
      settle = static_cast<int>(
          std::clamp(std::ceil(t_settle / period), double(kDwellMinSettlePeriods), double(kDwellMaxSettlePeriods)));
    }
    const long total = static_cast<long>(settle + opt.dwell_measure_periods) * steps;
    const long measure_from = static_cast<long>(settle) * steps;

    // sin/cos of ωt at the half steps of one period: the road and its derivatives are analytic.
    half_sin.resize(2 * static_cast<size_t>(steps));
    half_cos.resize(2 * static_cast<size_t>(steps));
    for (int j = 0; j < 2 * steps; ++j) {
      half_sin[j] = std::sin(kTwoPi * j / (2.0 * steps));
      half_cos[j] = std::cos(kTwoPi * j / (2.0 * steps));
    }
    auto road = [&](long half_index, double* u) {
      const size_t j = static_cast<size_t>(half_index % (2L * steps));
      u[0] = amp * half_sin[j];
      u[1] = amp * omega * half_cos[j];
      u[2] = -amp * omega * omega * half_sin[j];
    };

    // Start on the linear steady state at phase 0 plus the nonlinear part of the previous
    // frequency's final state (which also ended at phase 0): a linear model has nothing left to
    // settle, and a nonlinear one stays on the branch the sweep is on, as in a stepped-sine test
    // (and as harmonic balance's continuation does).
    lsolve.solve(omega, xl.data(), nullptr);
    for (int i = 0; i < n; ++i) {
      const double lin0 = (cd(0.0, -amp) * xl[i]).real();
      x[i] = lin0 + (have_prev ? prev_offset[i] : 0.0);
      lin_start[i] = lin0;
    }

    sre.assign(ny, 0.0);
    sim_.assign(ny, 0.0);
    std::string failure;
    double u0[ISD_N_INPUTS], uh[ISD_N_INPUTS], u1[ISD_N_INPUTS];
    for (long k = 0; k < total && failure.empty(); ++k) {
      road(2 * k, u0);
      road(2 * k + 1, uh);
      road(2 * k + 2, u1);
      if (k >= measure_from) {
        m.outputs(cache, x.data(), u0, y.data());
        const size_t j = static_cast<size_t>((2 * k) % (2L * steps));
        for (int o = 0; o < ny; ++o) {
          sre[o] += y[o] * half_sin[j];
          sim_[o] += y[o] * half_cos[j];
        }
      }
      m.rhs(cache, x.data(), u0, k1.data());
      for (int i = 0; i < n; ++i) xt[i] = x[i] + 0.5 * h * k1[i];
      m.rhs(cache, xt.data(), uh, k2.data());
      for (int i = 0; i < n; ++i) xt[i] = x[i] + 0.5 * h * k2[i];
      m.rhs(cache, xt.data(), uh, k3.data());
      for (int i = 0; i < n; ++i) xt[i] = x[i] + h * k3[i];
      m.rhs(cache, xt.data(), u1, k4.data());
      for (int i = 0; i < n; ++i) {
        x[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        if (!(std::abs(x[i]) <= kDwellBlowup)) {
          failure = "diverged at f = " + fmt(f) + " Hz, t = " + fmt((k + 1) * h) + " s, state " +
                    model->state_names[i] + " = " + fmt(x[i]);
          break;
        }
      }
    }
    if (failure.empty()) {
      const double w = 2.0 / (static_cast<double>(opt.dwell_measure_periods) * steps) / amp;
      for (int o = 0; o < ny; ++o) r.magnitude[o][fi] = std::hypot(sre[o], sim_[o]) * w;
      for (int i = 0; i < n; ++i) prev_offset[i] = x[i] - lin_start[i];
      have_prev = true;
    } else {
      for (int o = 0; o < ny; ++o) r.magnitude[o][fi] = kNaN;
      failures.push_back(failure);
      have_prev = false;
    }
  }
  report_failures(r, failures, Status::Diverged);
  return r;
}

}  // namespace isd::sim::detail
