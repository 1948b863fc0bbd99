// sim/src/inputs.cpp — covariance and frequency responses of a model with several inputs (several
// roads with delays and tracks, white-noise forces; isd/sim/inputs.h, docs/analysis.md).
//
// Why a module of its own: the single-road covariance (covariance.cpp, lyapunov.hpp) is a tuned
// fixed-size path with one road-filter state. Here the sizes vary with the number of roads, and
// delayed roads need lagged covariances, so plain dynamic Eigen is used. Every share goes through
// the same trusted Lyapunov solve (lyapunov_trust.hpp): bounded to 1e-8, refined, or refused.
#include "isd/sim/inputs.h"
#include "isd/sim/signals.h"

#include "analysis_internal.hpp"
#include "lyapunov_trust.hpp"

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace isd::sim {
using namespace detail;
InputResponses signal_responses(const Model& model, const std::vector<double>& p, const InputSet& set,
                                const std::vector<double>& f_hz);

namespace {

using cd = std::complex<double>;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// The linearisation with B, D split into the inputs: per road its q, q̇, q̈ columns, per force one.
struct Lin {
  int n = 0, ny = 0, nr = 0, nf = 0, nt = 0;
  Mat A, B, C, D;  // B: n × nu, D: ny × nu
  std::vector<double> tau, intensity;
  std::vector<int> track;
  Vec b(int road, int k) const { return B.col(3 * road + k); }
  Vec d(int road, int k) const { return D.col(3 * road + k); }
  Vec bf(int f) const { return B.col(3 * nr + f); }
  Vec df(int f) const { return D.col(3 * nr + f); }
};

Lin linearise(const Model& model, const double* p, const double* cache, double speed) {
  Lin l;
  l.n = model.n_states();
  l.ny = model.n_outputs();
  l.nr = model->n_roads;
  l.nf = model->n_forces;
  l.nt = model->n_tracks;
  const int nu = isd_model_n_inputs(&model.raw());
  RowMat A = RowMat::Zero(l.n, l.n), B = RowMat::Zero(l.n, nu), C = RowMat::Zero(l.ny, l.n), D = RowMat::Zero(l.ny, nu);
  model->linear(p, cache, A.data(), B.data(), C.data(), D.data());
  l.A = A;
  l.B = B;
  l.C = C;
  l.D = D;
  l.tau = road_delays(model, std::vector<double>(p, p + model.n_params()), speed);
  l.intensity = force_intensities(model, std::vector<double>(p, p + model.n_params()));
  l.track.assign(model->road_track, model->road_track + l.nr);
  return l;
}

/// Roads of one track with equal delays act as one input: their columns add.
struct Group {
  double tau = 0;
  Vec b0, b1, d0, d1;
};

std::vector<Group> groups_of(const Lin& l, int t) {
  std::vector<Group> out;
  for (int i = 0; i < l.nr; ++i) {
    if (l.track[static_cast<size_t>(i)] != t) continue;
    const double tau = l.tau[static_cast<size_t>(i)];
    auto it = std::find_if(out.begin(), out.end(), [&](const Group& g) { return g.tau == tau; });
    if (it == out.end()) {
      out.push_back({tau, Vec::Zero(l.n), Vec::Zero(l.n), Vec::Zero(l.ny), Vec::Zero(l.ny)});
      it = out.end() - 1;
    }
    it->b0 += l.b(i, 0);
    it->b1 += l.b(i, 1);
    it->d0 += l.d(i, 0);
    it->d1 += l.d(i, 1);
  }
  return out;
}

std::vector<double> row_of(const Mat& M, int o) {
  std::vector<double> v(static_cast<size_t>(M.cols()));
  for (int j = 0; j < M.cols(); ++j) v[static_cast<size_t>(j)] = M(o, j);
  return v;
}

/// Per output, the variance due to track t by the time-domain route (inputs.h).
bool track_variance_time(const Lin& l, const std::vector<Group>& gs, double a, double g, const std::vector<char>& skip,
                         Vec& var, std::vector<char>& ok, std::string& why) {
  const int n = l.n, K = static_cast<int>(gs.size()), m = K * n + 1;
  Mat Az = Mat::Zero(m, m);
  Mat G = Mat::Zero(m, 1);
  for (int k = 0; k < K; ++k) {
    Az.block(k * n, k * n, n, n) = l.A;
    Az.block(k * n, m - 1, n, 1) = gs[static_cast<size_t>(k)].b0 - a * gs[static_cast<size_t>(k)].b1;
    G.block(k * n, 0, n, 1) = g * gs[static_cast<size_t>(k)].b1;
  }
  Az(m - 1, m - 1) = -a;
  G(m - 1, 0) = g;
  // Output rows of each group over Z: y_k = C x_k + d0_k q.
  std::vector<Mat> c(static_cast<size_t>(K));
  for (int k = 0; k < K; ++k) {
    c[static_cast<size_t>(k)] = Mat::Zero(l.ny, m);
    c[static_cast<size_t>(k)].block(0, k * n, l.ny, n) = l.C;
    c[static_cast<size_t>(k)].col(m - 1) = gs[static_cast<size_t>(k)].d0;
  }
  // var_o = Σ_{i ≤ j} (2 − δ_ij) Cov(y_i(t − τ_i), y_j(t − τ_j)): the later of the two leads by
  // L = |τ_i − τ_j|, and E[Z(s + L) Z(s)ᵀ] = e^{A L} P, so each pair is the term
  // (c_later e^{A L}) P c_earlierᵀ, linear in P: the trust bound sees every term.
  std::vector<VarianceTerm> terms;
  for (int i = 0; i < K; ++i)
    for (int j = i; j < K; ++j) {
      const Group &gi = gs[static_cast<size_t>(i)], &gj = gs[static_cast<size_t>(j)];
      const bool i_later = gi.tau <= gj.tau;
      const double L = std::fabs(gi.tau - gj.tau);
      const Mat& cl = c[static_cast<size_t>(i_later ? i : j)];
      const Mat& ce = c[static_cast<size_t>(i_later ? j : i)];
      const Mat left = L > 0 ? Mat(cl * (Az * L).exp()) : cl;
      for (int o = 0; o < l.ny; ++o) terms.push_back({o, i == j ? 1.0 : 2.0, row_of(left, o), row_of(ce, o)});
    }
  return trusted_variances(Az, G, l.ny, terms, skip, var, ok, why);
}

/// (jωI − A)⁻¹ applied: H(jω) = C (jωI − A)⁻¹ (b0 + jω b1) + d0 per output, for each group.
struct FreqEval {
  const Lin& l;
  Eigen::MatrixXcd Cc;
  explicit FreqEval(const Lin& lin) : l(lin), Cc(lin.C.cast<cd>()) {}
  Eigen::PartialPivLU<Eigen::MatrixXcd> lu(double w) const {
    Eigen::MatrixXcd M = -l.A.cast<cd>();
    M.diagonal().array() += cd(0, w);
    return Eigen::PartialPivLU<Eigen::MatrixXcd>(M);
  }
  Eigen::VectorXcd response(const Eigen::PartialPivLU<Eigen::MatrixXcd>& f, double w, const Vec& b0, const Vec& b1,
                            const Vec& d0) const {
    const Eigen::VectorXcd rhs = b0.cast<cd>() + cd(0, w) * b1.cast<cd>();
    return Cc * f.solve(rhs) + d0.cast<cd>();
  }
};

/// ∫_0^Ω f(ω) dω on a geometric grid from ω_lo (ratio 1.01), each panel further split so that it
/// spans at most 1/8 of the fastest oscillation 2π/τ_max, 8-point Gauss–Legendre per panel.
template <class F>
Vec integrate(F f, int ny, double w_lo, double w_hi, double tau_span) {
  static const double x[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                              0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
  static const double wt[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                               0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  const double max_width = tau_span > 0 ? 2 * kPi / tau_span / 8 : kInf;
  Vec sum = Vec::Zero(ny);
  auto panel = [&](double lo, double hi) {
    const double h = 0.5 * (hi - lo), c = 0.5 * (hi + lo);
    for (int k = 0; k < 8; ++k) sum += (h * wt[k]) * f(c + h * x[k]);
  };
  auto split = [&](double lo, double hi) {
    const int pieces = std::max(1, static_cast<int>(std::ceil((hi - lo) / max_width)));
    for (int s = 0; s < pieces; ++s) panel(lo + (hi - lo) * s / pieces, lo + (hi - lo) * (s + 1) / pieces);
  };
  split(0, w_lo);
  for (double lo = w_lo; lo < w_hi; lo *= 1.01) split(lo, std::min(lo * 1.01, w_hi));
  return sum;
}

double spectral_scale(const Lin& l, double a) {
  Eigen::EigenSolver<Mat> es(l.A, false);
  double lo = a > 0 ? a : kInf, hi = a;
  for (int i = 0; i < es.eigenvalues().size(); ++i) {
    const double r = std::abs(es.eigenvalues()(i));
    if (r > 0) lo = std::min(lo, r), hi = std::max(hi, r);
  }
  return lo == kInf ? 1.0 : lo;
}

double spectral_max(const Lin& l) {
  Eigen::EigenSolver<Mat> es(l.A, false);
  double hi = 0;
  for (int i = 0; i < es.eigenvalues().size(); ++i) hi = std::max(hi, std::abs(es.eigenvalues()(i)));
  return hi;
}

/// Per output, the variance due to track t by the frequency-domain route: (1/π)∫_0^∞ |Σ H_k e^{−jωτ_k}|²
/// g²/(a² + ω²) dω, integrated to Ω = 1e4·max(|λ|, a) and the tail beyond Ω taken from H's
/// high-frequency limit h∞ = d0 + C b1 (the non-oscillating part Σ|h∞|² g²/(πΩ); the oscillating cross
/// terms are O(1/(Ω² Δτ)) there).
Vec track_variance_freq(const Lin& l, const std::vector<Group>& gs, double a, double g) {
  const FreqEval fe(l);
  double tmin = kInf, tmax = -kInf;
  for (const Group& gr : gs) tmin = std::min(tmin, gr.tau), tmax = std::max(tmax, gr.tau);
  const double W = 1e4 * std::max(spectral_max(l), a);
  auto f = [&](double w) {
    const auto lu = fe.lu(w);
    Eigen::VectorXcd h = Eigen::VectorXcd::Zero(l.ny);
    for (const Group& gr : gs) h += fe.response(lu, w, gr.b0, gr.b1, gr.d0) * std::exp(cd(0, -w * gr.tau));
    return Vec(h.cwiseAbs2() * (g * g / (a * a + w * w) / kPi));
  };
  const double w_lo = 1e-3 * std::min(spectral_scale(l, a), a > 0 ? a : kInf);
  Vec var = integrate(f, l.ny, w_lo, W, tmax - tmin);
  Vec hinf2 = Vec::Zero(l.ny);
  for (const Group& gr : gs) hinf2 += (gr.d0 + l.C * gr.b1).cwiseAbs2();
  return var + hinf2 * (g * g / (kPi * W));
}

/// Per output, the variance due to the force inputs: A P + P Aᵀ + Σ_f I_f b_f b_fᵀ = 0, var = C P Cᵀ
/// (time domain), or Σ_f (I_f/π)∫_0^∞|H_f|² dω (frequency route).
/// The variance of every output due to force k alone.
bool force_variance(const Lin& l, int k, DelayRoute route, const std::vector<char>& skip, Vec& var,
                    std::vector<char>& ok, std::string& why) {
  const double intensity = l.intensity[static_cast<size_t>(k)];
  if (route == DelayRoute::Frequency) {
    const FreqEval fe(l);
    const Vec zero_n = Vec::Zero(l.n), zero_y = Vec::Zero(l.ny);
    auto f = [&](double w) {
      const auto lu = fe.lu(w);
      return Vec(fe.response(lu, w, l.bf(k), zero_n, zero_y).cwiseAbs2() * (intensity / kPi));
    };
    const double W = 1e4 * spectral_max(l);
    var = integrate(f, l.ny, 1e-3 * spectral_scale(l, 0), W, 0);
    // Tail: H_f → C b_f/(jω), so ∫_W^∞ |H_f|² dω = |C b_f|²/W to leading order.
    var += (l.C * l.bf(k)).cwiseAbs2() * (intensity / (kPi * W));
    (void)skip;
    ok.assign(static_cast<size_t>(l.ny), 1);
    return true;
  }
  // One Lyapunov solve per force (each force's share is wanted, by rms(OUT, IN, ...)).
  const Mat G = std::sqrt(intensity) * l.bf(k);
  std::vector<VarianceTerm> terms;
  for (int o = 0; o < l.ny; ++o) terms.push_back({o, 1.0, row_of(l.C, o), row_of(l.C, o)});
  return trusted_variances(l.A, G, l.ny, terms, skip, var, ok, why);
}

}  // namespace

// lyapunov_trust.hpp
bool detail::trusted_variances(const Eigen::MatrixXd& A, const Eigen::MatrixXd& G, int ny,
                               const std::vector<VarianceTerm>& terms, const std::vector<char>& skip,
                               Eigen::VectorXd& var, std::vector<char>& ok, std::string& why) {
  TrustedLyapunov<Eigen::Dynamic> t;
  const typename TrustedLyapunov<Eigen::Dynamic>::Mat Ar = A;
  if (!t.run(Ar, G, ny, terms, skip)) {
    why = t.factored ? t.unstable_reason() + ": no stationary response" : "the linearisation has no real Schur form";
    return false;
  }
  var.resize(ny);
  ok.assign(static_cast<size_t>(ny), 1);
  for (int o = 0; o < ny; ++o) {
    var(o) = t.var[static_cast<size_t>(o)];
    if (!t.ok[static_cast<size_t>(o)]) {
      ok[static_cast<size_t>(o)] = 0;
      std::ostringstream os;
      os.precision(3);
      if (std::isinf(t.err[static_cast<size_t>(o)]))
        os << "the refinement of its variance does not converge even with quadruple-precision residuals (the "
              "Lyapunov operator is too ill-conditioned; stability margin "
           << t.schur.stability_margin() << ")";
      else
        os << "its variance " << var(o) << " has an error bound of " << t.err[static_cast<size_t>(o)] << ", over "
           << kVarianceTolerance << " relative";
      why = os.str();
    }
  }
  return true;
}

std::vector<double> road_delays(const Model& model, const std::vector<double>& p, double speed) {
  std::vector<double> tau(static_cast<size_t>(std::max(model->n_roads, 0)), 0.0);
  if (model->n_roads > 0 && model->road_delays) model->road_delays(p.data(), speed, tau.data());
  return tau;
}

std::vector<double> force_intensities(const Model& model, const std::vector<double>& p) {
  std::vector<double> out(static_cast<size_t>(std::max(model->n_forces, 0)), 0.0);
  if (model->n_forces > 0 && model->force_intensities) model->force_intensities(p.data(), out.data());
  return out;
}

RmsResult rms_inputs_covariance(const Model& model, const std::vector<double>& p, const RoadSpec& road,
                                DelayRoute route) {
  if (road.signals) return rms_signals_covariance(model, p, road, *road.signals);
  check_sizes(model, p);
  road.validate();
  RmsResult out;
  out.method = RmsMethod::Covariance;
  if (!road_order_supported(model, RmsMethod::Covariance, out)) return out;
  if (road.white_velocity())
    return failure(RmsMethod::Covariance, Status::Unsupported,
                   "f0 = 0 (white road velocity) is not supported for a network of several inputs yet");
  std::vector<double> cache(static_cast<size_t>(std::max(model->n_cache, 1)));
  if (!prepare_into(model, p.data(), cache.data(), RmsMethod::Covariance, out)) return out;
  const Lin l = linearise(model, p.data(), cache.data(), road.speed_m_per_s);
  for (size_t i = 0; i < l.tau.size(); ++i)
    if (!(l.tau[i] >= 0) || !std::isfinite(l.tau[i]))
      return failure(RmsMethod::Covariance, Status::Inadmissible,
                     "design not admissible for '" + model.name() + "': the delay of road '" + model->road_nodes[i] +
                         "' is " + std::to_string(l.tau[i]) + " s (it must be finite and not negative)");
  for (size_t k = 0; k < l.intensity.size(); ++k)
    if (!(l.intensity[k] >= 0) || !std::isfinite(l.intensity[k]))
      return failure(RmsMethod::Covariance, Status::Inadmissible,
                     "design not admissible for '" + model.name() + "': the intensity of force '" +
                         model->force_names[k] + "' is " + std::to_string(l.intensity[k]) + " (it must be ≥ 0)");
  if (!l.A.allFinite() || !l.B.allFinite() || !l.C.allFinite() || !l.D.allFinite())
    return failure(RmsMethod::Covariance, Status::Inadmissible,
                   "design not admissible for '" + model.name() + "': the linearisation is not finite");
  {
    const RowMat Ar = l.A;
    const StabilityVerdict v = stability_verdict(Ar.data(), l.n);  // the single-input route's test
    if (!v.stable)  // Re < 0: the near-marginal go to the trust bound, output by output
      return failure(RmsMethod::Covariance, Status::Unstable,
                     "the linearisation of '" + model.name() + "' is not asymptotically stable: " + v.reason());
  }
  const double a = road.pole(), g = road.gain();
  // Outputs that read a white input directly (a road's q̇ or q̈, or a force) have infinite RMS
  // whatever P is: not checked.
  std::vector<std::string> white(static_cast<size_t>(l.ny));
  std::vector<int> white_channel(static_cast<size_t>(l.ny), -1);
  std::vector<char> skip(static_cast<size_t>(l.ny), 0);
  for (int o = 0; o < l.ny; ++o) {
    std::string& w = white[static_cast<size_t>(o)];
    for (int i = 0; i < l.nr && w.empty(); ++i)
      if (l.D(o, 3 * i + 1) != 0 || l.D(o, 3 * i + 2) != 0 || model->output_input_order[o] >= 1) {
        w = "the road velocity at '" + std::string(model->road_nodes[i]) + "'";
        white_channel[static_cast<size_t>(o)] = model->road_track[i];
      }
    for (int k = 0; k < l.nf && w.empty(); ++k)
      if (l.D(o, 3 * l.nr + k) != 0) {
        w = "the white-noise force '" + std::string(model->force_names[k]) + "'";
        white_channel[static_cast<size_t>(o)] = l.nt + k;
      }
    skip[static_cast<size_t>(o)] = !w.empty();
  }
  Vec var = Vec::Zero(l.ny);
  std::string why;
  // Each channel's share (tracks, then forces): they are independent, so the variances add. An
  // output any share of which is not trusted is refused (lyapunov_trust.hpp).
  std::vector<Vec> share(static_cast<size_t>(l.nt + l.nf), Vec::Zero(l.ny));
  std::vector<char> trusted(static_cast<size_t>(l.ny), 1), ok;
  std::vector<std::string> refusal(static_cast<size_t>(l.ny));
  const auto merge = [&](const std::string& channel) {
    for (int o = 0; o < l.ny; ++o)
      if (!ok[static_cast<size_t>(o)] && trusted[static_cast<size_t>(o)]) {
        trusted[static_cast<size_t>(o)] = 0;
        refusal[static_cast<size_t>(o)] = "its share from " + channel + ": " + why;
      }
  };
  for (int t = 0; t < l.nt; ++t) {
    const std::vector<Group> gs = groups_of(l, t);
    if (gs.empty()) continue;
    Vec& v = share[static_cast<size_t>(t)];
    ok.assign(static_cast<size_t>(l.ny), 1);
    if (route == DelayRoute::Frequency) {
      v = track_variance_freq(l, gs, a, g);
    } else if (!track_variance_time(l, gs, a, g, skip, v, ok, why)) {
      return failure(RmsMethod::Covariance, Status::Unstable, "the linearisation of '" + model.name() + "': " + why);
    }
    merge("track '" + std::string(model->track_names[t]) + "'");
  }
  for (int k = 0; k < l.nf; ++k) {
    ok.assign(static_cast<size_t>(l.ny), 1);
    if (!force_variance(l, k, route, skip, share[static_cast<size_t>(l.nt + k)], ok, why))
      return failure(RmsMethod::Covariance, Status::Unstable, "the linearisation of '" + model.name() + "': " + why);
    merge("force '" + std::string(model->force_names[k]) + "'");
  }
  for (const Vec& v : share) var += v;
  out.rms.resize(static_cast<size_t>(l.ny));
  for (int o = 0; o < l.ny; ++o) out.rms[static_cast<size_t>(o)] = std::sqrt(std::max(var(o), 0.0));
  for (const Vec& v : share) {
    std::vector<double> row(static_cast<size_t>(l.ny));
    for (int o = 0; o < l.ny; ++o) row[static_cast<size_t>(o)] = std::max(v(o), 0.0);
    out.input_variance.push_back(std::move(row));
  }
  for (int o = 0; o < l.ny; ++o) {
    const auto k = static_cast<size_t>(o);
    if (!white[k].empty()) {
      out.rms[k] = kInf;
      const int channel = white_channel[k];
      if (channel >= 0 && static_cast<size_t>(channel) < out.input_variance.size())
        out.input_variance[static_cast<size_t>(channel)][k] = kInf;
      out.notes.push_back(std::string(model->output_names[o]) + " depends directly on " + white[k] +
                          ", which contains white noise: infinite RMS");
      continue;
    }
    if (trusted[k]) continue;
    out.rms[k] = std::numeric_limits<double>::quiet_NaN();
    for (auto& row : out.input_variance) row[k] = std::numeric_limits<double>::quiet_NaN();
    out.status = Status::Unsupported;
    out.reason = "ill-conditioned";
    out.notes.push_back(std::string(model->output_names[o]) + " refused (ill-conditioned): " + refusal[k]);
  }
  if (!out.ok()) {
    std::string names;
    for (int o = 0; o < l.ny; ++o)
      if (std::isnan(out.rms[static_cast<size_t>(o)]))
        names += (names.empty() ? "" : ", ") + std::string(model->output_names[o]);
    out.message = "the covariance of '" + model.name() + "' is ill-conditioned: " + names + " cannot be computed to " +
                  std::to_string(kVarianceTolerance / 2) + " relative; use --method simulation";
  }
  if (model->is_nonlinear) out.notes.push_back(model->is_nonlinear == 2 ? kKinkNote : kLinearisationNote);
  return out;
}

// Per input (isd/sim/signals.h), per unit amplitude of its quantity: a motion input of order r
// gives u = (Q, jωQ, −ω²Q)·(jω)^−r, a force u_f = 1; a delayed one is e^{−jωτ} later.
InputResponses signal_responses(const Model& model, const std::vector<double>& p, const InputSet& set,
                                const std::vector<double>& f_hz) {
  const Prepared prep = prepare(model, p);
  const int n = model.n_states(), ny = model.n_outputs(), nu = isd_model_n_inputs(&model.raw());
  std::vector<double> A(static_cast<size_t>(n * n)), B(static_cast<size_t>(n * nu)), C(static_cast<size_t>(ny * n)),
      D(static_cast<size_t>(ny * nu));
  model->linear(prep.p.data(), prep.cache.data(), A.data(), B.data(), C.data(), D.data());
  const Mat Am = Eigen::Map<RowMat>(A.data(), n, n), Bm = Eigen::Map<RowMat>(B.data(), n, nu),
            Cm = Eigen::Map<RowMat>(C.data(), ny, n), Dm = Eigen::Map<RowMat>(D.data(), ny, nu);
  const int road_block = 3 * (model->n_roads > 0 ? model->n_roads : 1);
  InputResponses out;
  for (const SignalInput& in : set.inputs) out.names.push_back(in.name), out.is_force.push_back(in.quantity == 3);
  out.h.assign(out.names.size(), std::vector<std::vector<cd>>(static_cast<size_t>(ny), std::vector<cd>(f_hz.size())));
  for (size_t i = 0; i < f_hz.size(); ++i) {
    const double w = 2 * kPi * f_hz[i];
    const cd s(0, w);
    const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(s * Eigen::MatrixXcd::Identity(n, n) - Am.cast<cd>());
    for (size_t c = 0; c < set.inputs.size(); ++c) {
      const SignalInput& in = set.inputs[c];
      Eigen::VectorXcd bu = Eigen::VectorXcd::Zero(nu);
      if (in.quantity == 3) {
        bu(road_block + in.slot) = 1.0;
      } else {
        const cd scale = std::pow(s, -in.quantity);
        for (int k = 0; k < 3; ++k) bu(3 * in.slot + k) = scale * std::pow(s, k);
      }
      const Eigen::VectorXcd h =
          (Cm.cast<cd>() * lu.solve(Bm.cast<cd>() * bu) + Dm.cast<cd>() * bu) * std::exp(cd(0, -w * in.delay));
      for (int o = 0; o < ny; ++o) out.h[c][static_cast<size_t>(o)][i] = h(o);
    }
  }
  return out;
}

InputResponses input_responses(const Model& model, const std::vector<double>& p, const RoadSpec& road,
                               const std::vector<double>& f_hz) {
  if (road.signals) return signal_responses(model, p, *road.signals, f_hz);
  const Prepared prep = prepare(model, p);
  const Lin l = linearise(model, prep.p.data(), prep.cache.data(), road.speed_m_per_s);
  const FreqEval fe(l);
  InputResponses out;
  for (int t = 0; t < l.nt; ++t) out.names.push_back(model->track_names[t]), out.is_force.push_back(false);
  for (int k = 0; k < l.nf; ++k) out.names.push_back(model->force_names[k]), out.is_force.push_back(true);
  out.h.assign(out.names.size(), std::vector<std::vector<cd>>(static_cast<size_t>(l.ny), std::vector<cd>(f_hz.size())));
  for (size_t i = 0; i < f_hz.size(); ++i) {
    const double w = 2 * kPi * f_hz[i];
    const auto lu = fe.lu(w);
    for (int r = 0; r < l.nr; ++r) {
      // Per unit profile amplitude: u = (Q, jωQ, −ω²Q) e^{−jωτ}.
      const Eigen::VectorXcd rhs =
          l.b(r, 0).cast<cd>() + cd(0, w) * l.b(r, 1).cast<cd>() - w * w * l.b(r, 2).cast<cd>();
      const Eigen::VectorXcd h = (fe.Cc * lu.solve(rhs) + l.d(r, 0).cast<cd>() + cd(0, w) * l.d(r, 1).cast<cd>() -
                                  w * w * l.d(r, 2).cast<cd>()) *
                                 std::exp(cd(0, -w * l.tau[static_cast<size_t>(r)]));
      for (int o = 0; o < l.ny; ++o) out.h[static_cast<size_t>(l.track[static_cast<size_t>(r)])][o][i] += h(o);
    }
    for (int k = 0; k < l.nf; ++k) {
      const Eigen::VectorXcd h = fe.Cc * lu.solve(l.bf(k).cast<cd>()) + l.df(k).cast<cd>();
      for (int o = 0; o < l.ny; ++o) out.h[static_cast<size_t>(l.nt + k)][o][i] = h(o);
    }
  }
  return out;
}

}  // namespace isd::sim
