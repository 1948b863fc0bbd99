// sim/src/hinf.cpp — the H∞ norm by the Hamiltonian level-set iteration (isd/sim/hinf.h,
// docs/hinf.md).
//
// For G(s) = c (sI − A)⁻¹ b + d with A stable and γ > |d|, let R = d² − γ² < 0 and
//   H(γ) = [ A − (d/R) b c     −(γ/R) b bᵀ      ]
//          [ (γ/R) cᵀ c        −Aᵀ + (d/R) cᵀ bᵀ ].
// jω is an eigenvalue of H(γ) exactly when |G(jω)| = γ (Boyd, Balakrishnan & Kabamba 1989). So the
// frequencies where |G| crosses a level are the imaginary parts of H's imaginary-axis eigenvalues,
// and the sets where |G| > γ are the intervals between them (Boyd & Balakrishnan 1990; Bruinsma &
// Steinbuch 1990: evaluate |G| between consecutive crossings, raise γ to the best, repeat — quadratic
// convergence). Here each best point is further refined by safeguarded Newton steps on f(ω) = |G|²
// inside its interval, so most outputs converge after two or three solves.
//
// Certification. Computed eigenvalues are near, not on, the axis, and a pair of crossings that
// merges at a peak leaves the axis as ±δ + jω* with δ ∝ √(γ − |G(jω*)|). So every eigenvalue with
// |Re λ| ≤ 1e-6·‖H‖∞ is a *candidate*, and |G| is evaluated there: a true crossing at level
// g = γ_lb·(1 + tol) has |G(jω)| = g (to rounding, ~1e-14 relative), a spurious candidate has |G| at
// most γ_lb. The value γ_lb is certified when no candidate reaches γ_lb·(1 + tol/2): then |G| < g at
// every frequency, and the norm is in [γ_lb, γ_lb·(1 + tol)].
#include "isd/sim/hinf.h"

#include "isd/sim/inputs.h"

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace isd::sim {

namespace {

using cd = std::complex<double>;
using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// |Re λ| ≤ kCandidate·‖H‖∞ makes an eigenvalue of H a candidate crossing (checked by evaluating |G|).
constexpr double kCandidate = 1e-6;
/// Peaks within this (relative) of the norm take part in the derivative (proximal_direction).
constexpr double kBand = 1e-2;

std::string fmt(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

/// |G(jω)| and its first two ω-derivatives from A's Hessenberg form A = Q T Qᵀ: each evaluation
/// eliminates jωI − T with adjacent-row pivoting (O(n²)) and reuses the factors for M⁻² b, M⁻³ b.
class Response {
 public:
  Response(int n, const Mat& A, const Vec& b, const Vec& c, double d) : n_(n), d_(d) {
    if (n_ > 0) {
      Eigen::HessenbergDecomposition<Mat> hess(A);
      T_ = hess.matrixH();
      const Mat Q = hess.matrixQ();
      bt_ = Q.transpose() * b;
      ct_ = Q.transpose() * c;
    }
    M_.resize(static_cast<size_t>(n_) * n_);
    l_.resize(static_cast<size_t>(n_));
    swap_.resize(static_cast<size_t>(n_));
    x_.resize(static_cast<size_t>(n_));
  }

  int evaluations = 0;

  /// G(jω); with g1/g2 non-null also dG/dω and d²G/dω².
  cd eval(double w, cd* g1 = nullptr, cd* g2 = nullptr) {
    ++evaluations;
    const int n = n_;
    if (n == 0) {
      if (g1) *g1 = 0;
      if (g2) *g2 = 0;
      return d_;
    }
    for (int i = 0; i < n; ++i) {
      cd* row = &M_[static_cast<size_t>(i) * n];
      for (int j = 0; j < n; ++j) row[j] = (j >= i - 1) ? cd(-T_(i, j), 0.0) : cd(0.0, 0.0);
      row[i] += cd(0.0, w);
    }
    for (int k = 0; k + 1 < n; ++k) {
      cd* a = &M_[static_cast<size_t>(k) * n];
      cd* r = &M_[static_cast<size_t>(k + 1) * n];
      const bool sw = std::norm(r[k]) > std::norm(a[k]);
      swap_[static_cast<size_t>(k)] = sw;
      if (sw)
        for (int j = k; j < n; ++j) std::swap(a[j], r[j]);
      const cd lk = a[k] == cd(0.0, 0.0) ? cd(0.0, 0.0) : r[k] / a[k];
      l_[static_cast<size_t>(k)] = lk;
      for (int j = k + 1; j < n; ++j) r[j] -= lk * a[j];
      r[k] = 0;
    }
    for (int i = 0; i < n; ++i) x_[static_cast<size_t>(i)] = bt_(i);
    solve();
    const cd G = dot() + d_;
    if (g1 != nullptr) {
      solve();
      *g1 = cd(0.0, -1.0) * dot();  // d/dω M⁻¹ = −j M⁻²
      if (g2 != nullptr) {
        solve();
        *g2 = -2.0 * dot();  // d²/dω² M⁻¹ = −2 M⁻³
      }
    }
    return G;
  }

 private:
  void solve() {
    const int n = n_;
    for (int k = 0; k + 1 < n; ++k) {
      if (swap_[static_cast<size_t>(k)]) std::swap(x_[static_cast<size_t>(k)], x_[static_cast<size_t>(k + 1)]);
      x_[static_cast<size_t>(k + 1)] -= l_[static_cast<size_t>(k)] * x_[static_cast<size_t>(k)];
    }
    for (int i = n - 1; i >= 0; --i) {
      const cd* row = &M_[static_cast<size_t>(i) * n];
      cd s = x_[static_cast<size_t>(i)];
      for (int j = i + 1; j < n; ++j) s -= row[j] * x_[static_cast<size_t>(j)];
      x_[static_cast<size_t>(i)] = s / row[i];
    }
  }
  cd dot() const {
    cd s = 0;
    for (int i = 0; i < n_; ++i) s += ct_(i) * x_[static_cast<size_t>(i)];
    return s;
  }

  int n_;
  double d_;
  Mat T_;
  Vec bt_, ct_;
  std::vector<cd> M_, l_, x_;
  std::vector<char> swap_;
};

/// The largest |G|² on [lo, hi] near w0 by Newton on f'(ω) = 0 with bisection as the safeguard
/// (the bracket moves to the side where f rises). Returns (ω, |G(jω)|): the last iterate, where f' = 0
/// to rounding — not the best value seen, which near the flat top picks a point ~√ε off the peak
/// (the derivatives at the peak need its frequency to full precision) — unless that iterate is lower
/// than the best beyond rounding.
std::pair<double, double> refine_peak(Response& G, double lo, double hi, double w0) {
  double w = w0, best_w = w0, best = -1.0, last_w = w0, last = -1.0;
  for (int it = 0; it < 60; ++it) {
    cd g1, g2;
    const cd g = G.eval(w, &g1, &g2);
    const double f = std::norm(g);
    const double f1 = 2.0 * (std::conj(g) * g1).real();
    const double f2 = 2.0 * (std::norm(g1) + (std::conj(g) * g2).real());
    last_w = w, last = f;
    if (f > best) best = f, best_w = w;
    if (f1 == 0.0) break;
    if (f1 > 0)
      lo = w;
    else
      hi = w;
    if (!(hi - lo > 4e-16 * std::max(std::abs(w), 1e-300))) break;
    double wn = f2 < 0 ? w - f1 / f2 : kNaN;
    if (!(wn > lo && wn < hi)) wn = 0.5 * (lo + hi);
    if (std::abs(wn - w) <= 2e-16 * std::abs(w)) break;
    w = wn;
  }
  if (last >= best * (1.0 - 1e-13)) return {last_w, std::sqrt(last)};
  return {best_w, std::sqrt(best)};
}

struct Hamiltonian {
  int n;
  const Mat& A;
  const Vec& b;
  const Vec& c;
  double d;
  int solves = 0;

  /// Candidate crossing frequencies (ω ≥ 0, sorted, duplicates merged) of level γ; false when the
  /// eigenvalue solver failed.
  bool candidates(double g, std::vector<double>& out) {
    ++solves;
    const double R = d * d - g * g;
    Mat H(2 * n, 2 * n);
    H.topLeftCorner(n, n) = A - (d / R) * b * c.transpose();
    H.topRightCorner(n, n) = (-g / R) * b * b.transpose();
    H.bottomLeftCorner(n, n) = (g / R) * c * c.transpose();
    H.bottomRightCorner(n, n) = -A.transpose() + (d / R) * c * b.transpose();
    const double scale = H.cwiseAbs().rowwise().sum().maxCoeff();
    Eigen::EigenSolver<Mat> es(H, /*computeEigenvectors=*/false);
    if (es.info() != Eigen::Success) return false;
    out.clear();
    const double tau = kCandidate * scale;
    for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
      const cd l = es.eigenvalues()(i);
      if (std::abs(l.real()) <= tau && l.imag() >= -tau) out.push_back(std::abs(l.imag()));
    }
    std::sort(out.begin(), out.end());
    std::vector<double> merged;
    for (double w : out)
      if (merged.empty() || w > merged.back() * (1 + 1e-15) + 1e-300) merged.push_back(w);
    out = merged;
    return true;
  }
};

/// Between consecutive sorted points: the geometric mean (arithmetic when one is 0).
double middle(double a, double b) { return a > 0 ? std::sqrt(a * b) : 0.5 * (a + b); }

/// The best of |G| over the points and their middles, refined by Newton between its neighbours.
void raise_bound(Response& G, std::vector<double> pts, double& lb, double& w_lb) {
  std::vector<double> all;
  for (size_t i = 0; i < pts.size(); ++i) {
    all.push_back(pts[i]);
    if (i + 1 < pts.size()) all.push_back(middle(pts[i], pts[i + 1]));
  }
  if (all.empty()) return;
  size_t best = 0;
  double best_v = -1;
  for (size_t i = 0; i < all.size(); ++i) {
    const double v = std::abs(G.eval(all[i]));
    if (v > best_v) best_v = v, best = i;
  }
  const double lo = best > 0 ? all[best - 1] : 0.0;
  const double hi = best + 1 < all.size() ? all[best + 1] : std::max(2.0 * all[best], 1e-300);
  const auto [w, v] = refine_peak(G, lo, hi, all[best]);
  if (v > lb) lb = v, w_lb = w;
  if (best_v > lb) lb = best_v, w_lb = all[best];
}

/// The initial test frequencies: 0 and the poles' frequencies |λ| and Im λ.
std::vector<double> pole_frequencies(const Mat& A) {
  std::vector<double> w{0.0};
  if (A.rows() > 0) {
    Eigen::EigenSolver<Mat> es(A, false);
    for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
      const cd l = es.eigenvalues()(i);
      w.push_back(std::abs(l));
      if (l.imag() > 0) w.push_back(l.imag());
    }
  }
  std::sort(w.begin(), w.end());
  w.erase(std::unique(w.begin(), w.end()), w.end());
  return w;
}

HinfSiso siso(const Mat& A, const Vec& b, const Vec& c, double d, const HinfOptions& o) {
  const int n = static_cast<int>(A.rows());
  HinfSiso r;
  Response G(n, A, b, c, d);
  double lb = std::abs(d), w_lb = kInf;
  const std::vector<double> w0 = pole_frequencies(A);
  raise_bound(G, w0, lb, w_lb);
  const bool reached = n > 0 && b.cwiseAbs().maxCoeff() != 0.0 && c.cwiseAbs().maxCoeff() != 0.0;
  if (!reached || !(lb > 0)) {
    // The transfer is the constant d, or G is 0 at every test point: then (d = 0 here) its numerator
    // has degree ≤ n − 1, so zeros at n or more distinct frequencies make G ≡ 0.
    r.evaluations = G.evaluations;
    if (reached && 2 * w0.size() - 1 < static_cast<size_t>(n)) {
      r.why = "|G| is 0 at every test frequency, too few to prove that G is identically 0";
      return r;
    }
    r.ok = true;
    r.value = std::abs(d);
    r.omega = d == 0.0 ? 0.0 : kInf;
    return r;
  }
  Hamiltonian H{n, A, b, c, d};
  std::vector<double> cand;
  for (int it = 0; it < o.max_iterations; ++it) {
    const double g = lb * (1.0 + o.tolerance);
    if (!H.candidates(g, cand)) {
      r.why = "the Hamiltonian eigenvalue solver did not converge at level " + fmt(g);
      break;
    }
    double top = 0;
    for (double w : cand) top = std::max(top, std::abs(G.eval(w)));
    if (top < lb * (1.0 + 0.5 * o.tolerance)) {
      r.ok = true;
      break;
    }
    const double before = lb;
    raise_bound(G, cand, lb, w_lb);
    if (!(lb > before)) {  // cannot happen in exact arithmetic: a candidate was above lb
      r.why = "the level-set iteration stalled at " + fmt(lb) + " (a crossing above it gave no higher point)";
      break;
    }
  }
  if (!r.ok && r.why.empty())
    r.why = "the level-set iteration did not certify the norm to " + fmt(o.tolerance) + " in " +
            std::to_string(o.max_iterations) + " Hamiltonian eigenvalue solves (last bound " + fmt(lb) + ")";
  r.value = lb;
  r.omega = w_lb;
  r.eigen_solves = H.solves;
  r.evaluations = G.evaluations;
  return r;
}

std::vector<double> active_peaks(const Mat& A, const Vec& b, const Vec& c, double d, double h, double rel,
                                 int* solves) {
  const int n = static_cast<int>(A.rows());
  std::vector<double> out;
  if (n == 0 || !(h > std::abs(d))) return out;
  Response G(n, A, b, c, d);
  Hamiltonian H{n, A, b, c, d};
  std::vector<double> cand;
  const double level = std::max(h * (1.0 - rel), std::abs(d) + 0.5 * (h - std::abs(d)));
  const bool ok = H.candidates(level, cand);
  if (solves != nullptr) *solves += H.solves;
  if (!ok) return out;
  cand.push_back(0.0);
  std::sort(cand.begin(), cand.end());
  for (size_t i = 0; i + 1 < cand.size(); ++i) {
    const double m = middle(cand[i], cand[i + 1]);
    if (!(std::abs(G.eval(m)) >= level)) continue;
    const auto [w, v] = refine_peak(G, cand[i], cand[i + 1], m);
    if (v >= h * (1.0 - rel)) {
      bool seen = false;
      for (double q : out) seen = seen || std::abs(q - w) <= 1e-9 * std::max(q, w);
      if (!seen) out.push_back(w);
    }
  }
  return out;
}

Mat row_major(int n, const double* A) {
  Mat M(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = A[i * n + j];
  return M;
}

// ─────────────────────────────── the model ───────────────────────────────

/// The linearisation and the chosen input's columns: the transfer is
///   G(s) = C (sI − A)⁻¹ (b0 + s b1 + s² b2) + d0 + s d1 + s² d2
/// (b1, b2, d1, d2 zero for a force), realised properly as C (sI − A)⁻¹ b + d with
///   b = b0 + A b1 + A² b2,  d = d0 + C b1 + C A b2,  and s·(d1 + C b2) + s²·d2 left over.
struct Channel {
  int n = 0, ny = 0;
  Mat A, C;
  Vec b0, b1, b2, d0, d1, d2;
  Vec b, d;              // the proper realisation
  Vec direct1, direct2;  // the improper parts per output
};

bool channel_of(const Model& model, const Prepared& prep, int input, const RoadSpec& road, Channel& ch, HinfResult& r) {
  const int n = model.n_states(), ny = model.n_outputs(), nu = isd_model_n_inputs(&model.raw());
  RowMat A = RowMat::Zero(n, n), B = RowMat::Zero(n, nu), C = RowMat::Zero(ny, n), D = RowMat::Zero(ny, nu);
  model->linear(prep.p.data(), prep.cache.data(), A.data(), B.data(), C.data(), D.data());
  ch.n = n;
  ch.ny = ny;
  ch.A = A;
  ch.C = C;
  ch.b0 = ch.b1 = ch.b2 = Vec::Zero(n);
  ch.d0 = ch.d1 = ch.d2 = Vec::Zero(ny);
  const int nr = model->n_roads, nt = model->n_tracks;
  auto add_road = [&](int road_index) {
    for (int k = 0; k < 3; ++k) {
      const int col = 3 * road_index + k;
      Vec& bk = k == 0 ? ch.b0 : k == 1 ? ch.b1 : ch.b2;
      Vec& dk = k == 0 ? ch.d0 : k == 1 ? ch.d1 : ch.d2;
      bk += B.col(col);
      dk += D.col(col);
    }
  };
  if (!several_inputs(model)) {
    add_road(0);
    r.from = "road";
  } else if (input < nt) {
    r.from = model->track_names[input];
    const std::vector<double> tau = road_delays(model, prep.p, road.speed_m_per_s);
    double t0 = kNaN;
    for (int i = 0; i < nr; ++i) {
      if (model->road_track[i] != input) continue;
      const double t = tau[static_cast<size_t>(i)];
      if (std::isnan(t0)) t0 = t;
      if (std::abs(t - t0) > 1e-12 * std::max({1.0, std::abs(t), std::abs(t0)})) {
        r.status = Status::Unsupported;
        r.reason = "delayed-roads";
        r.message = "the roads of track '" + r.from + "' of '" + model.name() +
                    "' have different delays: the transfer from its profile contains e^(-jw tau) and is not "
                    "rational, so the Hamiltonian method does not apply";
        return false;
      }
      add_road(i);
    }
  } else {
    const int f = input - nt;
    r.from = model->force_names[f];
    ch.b0 = B.col(3 * nr + f);
    ch.d0 = D.col(3 * nr + f);
  }
  ch.b = ch.b0 + ch.A * ch.b1 + ch.A * (ch.A * ch.b2);
  ch.d = ch.d0 + ch.C * ch.b1 + ch.C * (ch.A * ch.b2);
  ch.direct1 = ch.d1 + ch.C * ch.b2;
  ch.direct2 = ch.d2;
  return true;
}

/// The frequency responses' stability test (freq.cpp): an eigenvalue with Re ≥ −1e-10·max(1, |λ|max).
bool stable_or_refuse(const Model& model, const Mat& A, HinfResult& r) {
  if (A.rows() == 0) return true;
  Eigen::EigenSolver<Mat> es(A, false);
  double max_real = -kInf, max_abs = 0;
  cd worst;
  for (Eigen::Index i = 0; i < es.eigenvalues().size(); ++i) {
    const cd l = es.eigenvalues()(i);
    if (l.real() > max_real) max_real = l.real(), worst = l;
    max_abs = std::max(max_abs, std::abs(l));
  }
  if (es.info() == Eigen::Success && max_real <= -1e-10 * std::max(1.0, max_abs)) return true;
  r.status = Status::Unstable;
  r.reason = "unstable";
  r.message = "the linearisation of '" + model.name() + "' has eigenvalue " + fmt(worst.real()) +
              (worst.imag() < 0 ? " - " : " + ") + fmt(std::abs(worst.imag())) +
              "j with Re >= 0 (an undamped, marginal or unstable mode): its frequency response has no finite peak";
  return false;
}

int resolve_input(const Model& model, int input) {
  const int channels = several_inputs(model) ? model->n_tracks + model->n_forces : 1;
  if (input == -1) {
    if (channels != 1) {
      std::string names;
      for (const auto& s : hinf_input_names(model)) names += (names.empty() ? "" : ", ") + s;
      throw std::invalid_argument("model '" + model.name() + "' has " + std::to_string(channels) + " inputs (" + names +
                                  "): name the one the H-infinity norm is from");
    }
    return 0;
  }
  if (input < 0 || input >= channels)
    throw std::invalid_argument("hinf: input index " + std::to_string(input) + " out of range for model '" +
                                model.name() + "'");
  return input;
}

HinfResult run(const Model& model, const std::vector<double>& p, int input, const RoadSpec& road, const HinfOptions& o,
               Channel& ch, Prepared& prep, std::vector<HinfSiso>* per_output) {
  if (static_cast<int>(p.size()) != model.n_params())
    throw std::invalid_argument("hinf: model '" + model.name() + "' takes " + std::to_string(model.n_params()) +
                                " parameters, got " + std::to_string(p.size()));
  if (!(o.tolerance >= 1e-13 && o.tolerance <= 0.1))
    throw std::invalid_argument("hinf: tolerance must be in [1e-13, 0.1], got " + fmt(o.tolerance));
  if (o.max_iterations < 1) throw std::invalid_argument("hinf: max_iterations must be at least 1");
  input = resolve_input(model, input);
  HinfResult r;
  r.linearised = model->is_nonlinear != 0;
  try {
    prep = prepare(model, p);
  } catch (const InadmissibleError& e) {
    r.status = Status::Inadmissible;
    r.message = e.what();
    return r;
  }
  if (!channel_of(model, prep, input, road, ch, r)) return r;
  if (!(ch.A.allFinite() && ch.b.allFinite() && ch.C.allFinite() && ch.d.allFinite())) {
    r.status = Status::Inadmissible;
    r.message = "model '" + model.name() + "': linearisation is not finite for these parameters";
    return r;
  }
  if (!stable_or_refuse(model, ch.A, r)) return r;
  const double scale = 1.0 + ch.C.cwiseAbs().maxCoeff() * (1.0 + ch.A.cwiseAbs().maxCoeff());
  for (int out = 0; out < ch.ny; ++out) {
    const std::string name = model->output_names[out];
    if (std::abs(ch.direct1(out)) > 1e-12 * scale || std::abs(ch.direct2(out)) > 1e-12 * scale) {
      r.value.push_back(kInf);
      r.frequency_hz.push_back(kInf);
      r.notes.push_back(name + " depends on a derivative of " + r.from +
                        "'s displacement directly: |G(jw)| grows without bound with frequency");
      if (per_output) per_output->push_back({});
      continue;
    }
    const Vec c = ch.C.row(out).transpose();
    HinfSiso s = siso(ch.A, ch.b, c, ch.d(out), o);
    r.eigen_solves += s.eigen_solves;
    if (!s.ok) {
      r.status = Status::Unsupported;
      r.reason = "not-certified";
      r.message = "H-infinity norm of " + name + " from " + r.from + " in '" + model.name() + "': " + s.why;
      r.value.clear();
      r.frequency_hz.clear();
      return r;
    }
    r.value.push_back(s.value);
    r.frequency_hz.push_back(s.omega / kTwoPi);
    if (per_output) per_output->push_back(s);
  }
  return r;
}

}  // namespace

HinfSiso hinf_siso(int n, const double* A, const double* b, const double* c, double d, const HinfOptions& options) {
  return siso(row_major(n, A), Eigen::Map<const Vec>(b, n), Eigen::Map<const Vec>(c, n), d, options);
}

std::vector<double> hinf_active_peaks(int n, const double* A, const double* b, const double* c, double d, double h,
                                      double relative, int* eigen_solves) {
  return active_peaks(row_major(n, A), Eigen::Map<const Vec>(b, n), Eigen::Map<const Vec>(c, n), d, h, relative,
                      eigen_solves);
}

std::vector<std::string> hinf_input_names(const Model& model) {
  std::vector<std::string> out;
  if (!several_inputs(model)) return out;
  for (int t = 0; t < model->n_tracks; ++t) out.emplace_back(model->track_names[t]);
  for (int f = 0; f < model->n_forces; ++f) out.emplace_back(model->force_names[f]);
  return out;
}

HinfResult hinf(const Model& model, const std::vector<double>& p, int input, const RoadSpec& road,
                const HinfOptions& options) {
  Channel ch;
  Prepared prep;
  return run(model, p, input, road, options, ch, prep, nullptr);
}

namespace {

/// The descent direction of max_i h_i (peaks h, gradients g; several within kBand of the highest):
/// the dual of the proximal step min_s max_i (h_i + g_i·s) + |s|²/(2κ), i.e. λ maximising
/// Σλ_i h_i − (κ/2)|Σλ_i g_i|² over the simplex (Frank–Wolfe, exact line search), returned as Σλ_i g_i.
/// |·| is the metric of the step that will be taken along −Σλ_i g_i (HinfOptions::metric): the
/// combination that is a common descent of the peaks depends on it.
/// With κ = kBand·h_max/max|g_i − g_j|² the direction is the highest peak's gradient at the band's
/// edge and the minimum-norm element of the hull (0 at a minimax point) where the peaks are equal;
/// in between it steers a descent towards balancing them, as a bundle method's step does.
std::vector<double> proximal_direction(const std::vector<double>& h, const std::vector<std::vector<double>>& g,
                                       const std::vector<double>& metric) {
  const size_t m = g.size(), nw = g.front().size();
  if (m == 1) return g.front();
  auto wt = [&](size_t i) { return i < metric.size() ? metric[i] : 1.0; };
  auto dot = [&](const std::vector<double>& a, const std::vector<double>& b) {
    double s = 0;
    for (size_t i = 0; i < a.size(); ++i) s += wt(i) * a[i] * b[i];
    return s;
  };
  double spread = 0, hmax = 0;
  for (size_t i = 0; i < m; ++i) {
    hmax = std::max(hmax, h[i]);
    for (size_t j = 0; j < i; ++j) {
      double d2 = 0;
      for (size_t k = 0; k < nw; ++k) d2 += wt(k) * (g[i][k] - g[j][k]) * (g[i][k] - g[j][k]);
      spread = std::max(spread, d2);
    }
  }
  if (!(spread > 0)) return g.front();
  const double kappa = kBand * hmax / spread;
  std::vector<double> lam(m, 0.0), x(nw);
  size_t top = 0;
  for (size_t i = 1; i < m; ++i)
    if (h[i] > h[top]) top = i;
  lam[top] = 1;
  x = g[top];
  for (int it = 0; it < 200; ++it) {
    // ∂/∂λ_i of the dual: h_i − κ g_i·x; move towards the best vertex.
    size_t k = 0;
    double best = -kInf, cur = 0;
    for (size_t i = 0; i < m; ++i) {
      const double v = h[i] - kappa * dot(g[i], x);
      cur += lam[i] * v;
      if (v > best) best = v, k = i;
    }
    if (!(best > cur + 1e-16 * hmax)) break;
    std::vector<double> dir(nw);
    for (size_t i = 0; i < nw; ++i) dir[i] = g[k][i] - x[i];
    const double dd = dot(dir, dir);
    if (!(dd > 0)) break;
    const double t = std::clamp((best - cur) / (kappa * dd), 0.0, 1.0);
    if (!(t > 0)) break;
    for (size_t i = 0; i < m; ++i) lam[i] *= 1 - t;
    lam[k] += t;
    for (size_t i = 0; i < nw; ++i) x[i] += t * dir[i];
  }
  return x;
}

}  // namespace

HinfGradient hinf_gradient(const Model& model, const std::vector<double>& p, int input, const RoadSpec& road,
                           const std::vector<int>& wrt, const HinfOptions& options) {
  const int np = model.n_params();
  std::vector<int> ks = wrt;
  if (ks.empty())
    for (int k = 0; k < np; ++k) ks.push_back(k);
  for (int k : ks)
    if (k < 0 || k >= np)
      throw std::invalid_argument("hinf_gradient: parameter index " + std::to_string(k) + " out of range for model '" +
                                  model.name() + "'");
  HinfGradient out;
  if (model->linear_p == nullptr) {
    out.value.status = Status::Unsupported;
    out.value.message =
        "model '" + model.name() + "' does not provide linear_p (the parameter derivatives of its linearisation)";
    return out;
  }
  Channel ch;
  Prepared prep;
  std::vector<HinfSiso> per;
  out.value = run(model, p, input, road, options, ch, prep, &per);
  HinfResult& r = out.value;
  if (!r.ok()) return out;
  input = resolve_input(model, input);
  const int n = ch.n, ny = ch.ny, nu = isd_model_n_inputs(&model.raw());
  std::vector<double> dA(static_cast<size_t>(np) * n * n), dB(static_cast<size_t>(np) * n * nu),
      dC(static_cast<size_t>(np) * ny * n), dD(static_cast<size_t>(np) * ny * nu);
  model->linear_p(prep.p.data(), prep.cache.data(), dA.data(), dB.data(), dC.data(), dD.data());
  // The columns of u that this input's transfer reads, with their power of s: (column, k).
  std::vector<std::pair<int, int>> cols;
  if (!several_inputs(model)) {
    for (int k = 0; k < 3; ++k) cols.emplace_back(k, k);
  } else if (input < model->n_tracks) {
    for (int i = 0; i < model->n_roads; ++i)
      if (model->road_track[i] == input)
        for (int k = 0; k < 3; ++k) cols.emplace_back(3 * i + k, k);
  } else {
    cols.emplace_back(3 * model->n_roads + (input - model->n_tracks), 0);
  }
  const size_t nw = ks.size();
  out.d_value.assign(static_cast<size_t>(ny) * nw, kNaN);
  r.active_peaks.assign(static_cast<size_t>(ny), 0);
  for (int o = 0; o < ny; ++o) {
    const double h = r.value[static_cast<size_t>(o)];
    if (!(h > 0) || !std::isfinite(h) || !std::isfinite(r.frequency_hz[static_cast<size_t>(o)])) continue;
    const Vec c = ch.C.row(o).transpose();
    std::vector<double> peaks = active_peaks(ch.A, ch.b, c, ch.d(o), h, kBand, &r.eigen_solves);
    const double w_main = per[static_cast<size_t>(o)].omega;
    bool has_main = false;
    for (double w : peaks) has_main = has_main || std::abs(w - w_main) <= 1e-6 * std::max(w, w_main);
    if (!has_main) peaks.insert(peaks.begin(), w_main);
    r.active_peaks[static_cast<size_t>(o)] = static_cast<int>(peaks.size());
    std::vector<std::vector<double>> grads;
    std::vector<double> heights;
    for (double w : peaks) {
      const cd jw(0.0, w);
      Eigen::MatrixXcd M = jw * Eigen::MatrixXcd::Identity(n, n) - ch.A.cast<cd>();
      const Eigen::VectorXcd u = ch.b0.cast<cd>() + jw * ch.b1.cast<cd>() + (jw * jw) * ch.b2.cast<cd>();
      Eigen::PartialPivLU<Eigen::MatrixXcd> lu(M);
      const Eigen::VectorXcd x = lu.solve(u);
      Eigen::PartialPivLU<Eigen::MatrixXcd> lut(M.transpose());
      const Eigen::VectorXcd y = lut.solve(c.cast<cd>());
      const cd G = c.cast<cd>().dot(x) + ch.d0(o) + jw * ch.d1(o) + jw * jw * ch.d2(o);
      std::vector<double> g(nw);
      for (size_t wi = 0; wi < nw; ++wi) {
        const int k = ks[wi];
        const double* dAk = dA.data() + static_cast<size_t>(k) * n * n;
        const double* dBk = dB.data() + static_cast<size_t>(k) * n * nu;
        const double* dCk = dC.data() + static_cast<size_t>(k) * ny * n;
        const double* dDk = dD.data() + static_cast<size_t>(k) * ny * nu;
        cd dG = 0;
        for (int i = 0; i < n; ++i) {
          cd dAx = 0;
          for (int j = 0; j < n; ++j) dAx += dAk[i * n + j] * x(j);
          cd du = 0;
          for (const auto& [col, pw] : cols) du += dBk[i * nu + col] * std::pow(jw, pw);
          dG += y(i) * (dAx + du) + dCk[o * n + i] * x(i);
        }
        for (const auto& [col, pw] : cols) dG += dDk[o * nu + col] * std::pow(jw, pw);
        g[wi] = (std::conj(G) * dG).real() / std::abs(G);
      }
      grads.push_back(g);
      heights.push_back(std::abs(G));
    }
    const std::vector<double> g = proximal_direction(heights, grads, options.metric);
    for (size_t wi = 0; wi < nw; ++wi) out.d_value[static_cast<size_t>(o) * nw + wi] = g[wi];
  }
  return out;
}

}  // namespace isd::sim
