// sim/src/signals.cpp — the stationary covariance of a model under its stochastic signal inputs
// (isd/sim/signals.h, docs/inputs.md).
//
// The linearisation ẋ = A x + B u, y = C x + D u is driven through u by each stochastic input's
// generator ξ̇ = Ag ξ + e w, u = Cu ξ + Du w (signals_internal.hpp). A generator of a velocity or
// acceleration input holds integrators (eigenvalues 0), so the augmented system has no stationary
// law as a whole; an output may still have one. The route:
//  1. undamped modes of A (Re λ = 0) that the inputs reach make the outputs that see them
//     non-stationary; those the inputs do not reach are deflated (their eigenvalue moved to −1
//     with the spectral projector, which changes no stationary output);
//  2. x = x̃ + T ξ with A T − T Ag + B Cu = 0 (Sylvester; A now stable, Ag's spectrum 0 and the
//     filters' poles) decouples the model from the generator: x̃̇ = A x̃ + (B Du − T Bg) w and
//     y = C x̃ + (C T + D Cu) ξ + D Du w;
//  3. per generator, (C T + D Cu)_o ξ is P(s)/(den(s) s^r) w with P read off the canonical form:
//     the output is stationary iff P's r lowest coefficients vanish (a random walk otherwise), and
//     then that part is P(s)/s^r / den(s), realised on den's own states, driven by the same w;
//  4. one Lyapunov equation on the stable [x̃; η] per noise source (complex Schur, Bartels–Stewart).
#include "isd/sim/signals.h"

#include "analysis_internal.hpp"
#include "lyapunov_trust.hpp"
#include "signals_internal.hpp"

#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/KroneckerProduct>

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

bool InputSet::any_stochastic() const {
  return std::any_of(inputs.begin(), inputs.end(), [&](const SignalInput& s) {
    return inputs[static_cast<size_t>(root(static_cast<int>(&s - inputs.data())))].stochastic();
  });
}
bool InputSet::any_deterministic() const {
  return std::any_of(inputs.begin(), inputs.end(), [&](const SignalInput& s) {
    return !inputs[static_cast<size_t>(root(static_cast<int>(&s - inputs.data())))].stochastic();
  });
}

namespace detail {

void build_generators(const InputSet& set, const RoadSpec& road, std::vector<Generator>& gens,
                      std::vector<NoiseSource>& sources) {
  gens.clear();
  sources.clear();
  std::map<int, int> source_of_root, source_of_track;
  for (size_t i = 0; i < set.inputs.size(); ++i) {
    const int ri = set.root(static_cast<int>(i));
    const SignalInput& root = set.inputs[static_cast<size_t>(ri)];
    if (!root.stochastic()) continue;
    const SignalInput& in = set.inputs[i];
    Generator g;
    g.input = static_cast<int>(i);
    g.r = in.quantity == 3 ? 0 : in.quantity;
    if (root.kind == SignalKind::Road) {
      const double a = road.pole(), gain = road.gain();
      g.intensity = 1.0;
      g.num = {gain};
      if (a > 0)
        g.den = {a, 1.0};
      else
        g.den = {1.0}, g.r += 1;  // f0 = 0: the road velocity is white
      auto [it, fresh] = source_of_track.emplace(root.track, static_cast<int>(sources.size()));
      if (fresh) sources.push_back({"track " + std::to_string(root.track), 1.0});
      g.source = it->second;
    } else {
      g.intensity = root.intensity;
      g.num = root.num;
      g.den = root.den;
      auto [it, fresh] = source_of_root.emplace(ri, static_cast<int>(sources.size()));
      if (fresh) sources.push_back({root.name, root.intensity});
      g.source = it->second;
    }
    g.d = static_cast<int>(g.den.size()) - 1;
    const int N = g.d + g.r;
    // Dg = den · s^r: ascending coefficients a_0 … a_N (a_N = 1).
    std::vector<double> a(static_cast<size_t>(N) + 1, 0.0);
    for (int j = 0; j <= g.d; ++j) a[static_cast<size_t>(j + g.r)] = g.den[static_cast<size_t>(j)];
    g.Ag = Eigen::MatrixXd::Zero(N, N);
    for (int j = 0; j + 1 < N; ++j) g.Ag(j, j + 1) = 1.0;
    for (int j = 0; j < N; ++j) g.Ag(N - 1, j) = -a[static_cast<size_t>(j)];
    g.Cg = Eigen::MatrixXd::Zero(3, N);
    const int kmax = in.quantity == 3 ? 0 : 2;
    for (int k = 0; k <= kmax; ++k)
      for (size_t j = 0; j < g.num.size(); ++j) {
        const double nj = g.num[j];
        if (nj == 0.0) continue;
        const int m = static_cast<int>(j) + k;  // q^(k) gets nj · z^(m)
        if (m < N) {
          g.Cg(k, m) += nj;
        } else if (m == N) {
          for (int c = 0; c < N; ++c) g.Cg(k, c) -= nj * a[static_cast<size_t>(c)];
          g.dg(k) += nj;
        } else {
          g.defined[k] = false;
        }
      }
    for (int k = kmax + 1; k < 3; ++k) g.defined[k] = true;  // a force has no derivatives in u
    gens.push_back(std::move(g));
  }
}

}  // namespace detail

namespace {

using Mat = Eigen::MatrixXd;
using CMat = Eigen::MatrixXcd;
constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string show(double v) {
  std::ostringstream o;
  o.precision(4);
  o << v;
  return o.str();
}

/// The linearisation at p as dense matrices.
struct Linear {
  Mat A, B, C, D;
};

Linear linearise(const Model& model, const Prepared& pr) {
  const int n = model.n_states(), ny = model.n_outputs(), nu = isd_model_n_inputs(&model.raw());
  std::vector<double> A(static_cast<size_t>(n * n)), B(static_cast<size_t>(n * nu)), C(static_cast<size_t>(ny * n)),
      D(static_cast<size_t>(ny * nu));
  model->linear(pr.p.data(), pr.cache.data(), A.data(), B.data(), C.data(), D.data());
  using RM = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Linear l;
  l.A = Eigen::Map<RM>(A.data(), n, n);
  l.B = Eigen::Map<RM>(B.data(), n, nu);
  l.C = Eigen::Map<RM>(C.data(), ny, n);
  l.D = Eigen::Map<RM>(D.data(), ny, nu);
  return l;
}

/// Everything of the route up to the Lyapunov solves.
struct Plan {
  RmsResult r;  ///< status, refused, notes so far
  Mat F, G, H;  ///< the stable reduced system [x̃; η]: ż = F z + G w, y = H z
  std::vector<NoiseSource> sources;
  bool ok = true;
};

const char* quantity_word(int q) {
  return q == 0 ? "displacement" : q == 1 ? "velocity" : q == 2 ? "acceleration" : "force";
}

Plan plan(const Model& model, const std::vector<double>& p, const RoadSpec& road, const InputSet& set) {
  Plan out;
  RmsResult& r = out.r;
  r.method = RmsMethod::Covariance;
  const int ny = model.n_outputs();
  r.refused.assign(static_cast<size_t>(ny), "");
  const auto fail = [&](Status s, const std::string& why) {
    r.status = s;
    r.message = why;
    out.ok = false;
    return out;
  };
  Prepared pr;
  try {
    pr = prepare(model, p);
  } catch (const InadmissibleError& e) {
    return fail(Status::Inadmissible, e.what());
  }
  const Linear L = linearise(model, pr);
  const int n = model.n_states();
  std::vector<Generator> gens;
  build_generators(set, road, gens, out.sources);
  const int M = static_cast<int>(out.sources.size());
  if (M == 0)
    return fail(Status::Unsupported,
                "the network has no stochastic input: no stationary RMS (the "
                "deterministic inputs are seen by 'isd simulate')");
  // Delays between stochastic inputs of one source: not in this route.
  {
    std::map<int, double> delay_of_source;
    for (const Generator& g : gens) {
      const SignalInput& in = set.inputs[static_cast<size_t>(g.input)];
      const double tau = in.delay;
      const auto [it, fresh] = delay_of_source.emplace(g.source, tau);
      if (!fresh && std::fabs(it->second - tau) > 0)
        return fail(Status::Unsupported,
                    "inputs '" + in.name +
                        "' and another input of the same random signal are delayed against each "
                        "other: the covariance of signal inputs does not take delays (use --method simulation)");
    }
  }
  int Ng = 0;
  for (const Generator& g : gens) Ng += g.states();
  const int nu = static_cast<int>(L.B.cols());
  Mat Ag = Mat::Zero(Ng, Ng), Bg = Mat::Zero(Ng, M), Cu = Mat::Zero(nu, Ng), Du = Mat::Zero(nu, M);
  std::vector<int> offset;
  int off = 0;
  for (const Generator& g : gens) {
    const int N = g.states();
    offset.push_back(off);
    const SignalInput& in = set.inputs[static_cast<size_t>(g.input)];
    Ag.block(off, off, N, N) = g.Ag;
    if (N > 0) Bg(off + N - 1, g.source) = 1.0;
    const int kmax = in.quantity == 3 ? 0 : 2;
    for (int k = 0; k <= kmax; ++k) {
      const int col = input_column(model, in, k);
      const double bnorm = L.B.col(col).norm(), dnorm = L.D.col(col).norm();
      if (!g.defined[k]) {
        if (bnorm > 0)
          return fail(Status::Unsupported, "the dynamics use the " + std::string(k == 1 ? "velocity" : "acceleration") +
                                               " of node '" + in.node + "', which under input '" + in.name +
                                               "' is the derivative of white noise (not defined): give the input "
                                               "a filter that rolls off, or drive a higher quantity");
        if (dnorm > 0)
          for (int o = 0; o < ny; ++o)
            if (L.D(o, col) != 0)
              r.refused[static_cast<size_t>(o)] = "it reads the derivative of white noise (input '" + in.name + "')";
        continue;
      }
      if (N > 0) Cu.block(col, off, 1, N) += g.Cg.block(k, 0, 1, N);
      Du(col, g.source) += g.dg(k);
    }
    off += N;
  }
  // 1. Undamped (or unstable) modes of A.
  Mat A = L.A, B = L.B;
  if (n > 0) {
    Eigen::ComplexEigenSolver<CMat> es(A.cast<std::complex<double>>());
    const CMat V = es.eigenvectors();
    const Eigen::VectorXcd lam = es.eigenvalues();
    Eigen::FullPivLU<CMat> lu(V);
    if (!lu.isInvertible()) return fail(Status::Unsupported, "the linearisation is defective (no eigenbasis)");
    const CMat W = lu.inverse();  // rows: left eigenvectors, W V = I
    const double scale = std::max(1.0, A.norm());
    CMat shift = CMat::Zero(n, n);
    const Mat Bin(B * Cu), Bw(B * Du);
    bool any = false;
    for (int i = 0; i < n; ++i) {
      const std::complex<double> l = lam(i);
      if (l.real() < -1e-9 * std::max(1.0, std::abs(l))) continue;
      if (l.real() > 1e-9 * scale) {
        std::ostringstream m;
        m << "the linearisation is unstable: eigenvalue " << l.real() << (l.imag() < 0 ? " - " : " + ")
          << std::fabs(l.imag()) << "i";
        return fail(Status::Unstable, m.str());
      }
      // Does any input reach this mode?
      const Eigen::RowVectorXcd w = W.row(i);
      const double reach = (w * Bin.cast<std::complex<double>>()).norm() + (w * Bw.cast<std::complex<double>>()).norm();
      const double ref = w.norm() * (Bin.norm() + Bw.norm());
      const Eigen::VectorXcd v = V.col(i);
      if (reach > 1e-9 * std::max(ref, 1e-300)) {
        const double fhz = std::fabs(l.imag()) / (2 * kPi);
        for (int o = 0; o < ny; ++o)
          if (std::abs((L.C.row(o).cast<std::complex<double>>() * v)(0)) > 1e-9 * L.C.row(o).norm() * v.norm() &&
              r.refused[static_cast<size_t>(o)].empty())
            r.refused[static_cast<size_t>(o)] =
                fhz > 0
                    ? "the inputs excite an undamped mode at " + show(fhz) + " Hz that it sees: no stationary variance"
                    : "the inputs excite a mode with eigenvalue 0 (a free drift) that it sees: no stationary variance";
      }
      shift += (std::complex<double>(-1.0, 0.0) - l) * v * w;
      any = true;
    }
    if (any) {
      CMat Pi = CMat::Zero(n, n);
      for (int i = 0; i < n; ++i)
        if (lam(i).real() >= -1e-9 * std::max(1.0, std::abs(lam(i)))) Pi += V.col(i) * W.row(i);
      A = (A.cast<std::complex<double>>() + shift).real();
      B = ((CMat::Identity(n, n) - Pi) * B.cast<std::complex<double>>()).real();
    }
  }
  // 2. Decouple: A T − T Ag = −B Cu.
  Mat T = Mat::Zero(n, Ng);
  if (n > 0 && Ng > 0) {
    const Mat K = Eigen::kroneckerProduct(Mat::Identity(Ng, Ng), A) -
                  Eigen::kroneckerProduct(Ag.transpose(), Mat::Identity(n, n));
    const Mat rhs = -(B * Cu);
    const Eigen::VectorXd vt = K.partialPivLu().solve(Eigen::Map<const Eigen::VectorXd>(rhs.data(), rhs.size()));
    T = Eigen::Map<const Mat>(vt.data(), n, Ng);
  }
  const Mat Gx = B * Du - T * Bg;
  const Mat Hxi = L.C * T + L.D * Cu;
  const Mat J = L.D * Du;
  const Mat scale_xi = L.C.cwiseAbs() * T.cwiseAbs() + L.D.cwiseAbs() * Cu.cwiseAbs();
  // 3. Per generator: random walks refused, the rest on den's own states.
  int Nred = n;
  for (const Generator& g : gens) Nred += g.d;
  out.F = Mat::Zero(Nred, Nred);
  out.G = Mat::Zero(Nred, M);
  out.H = Mat::Zero(ny, Nred);
  out.F.topLeftCorner(n, n) = A;
  out.G.topRows(n) = Gx;
  out.H.leftCols(n) = L.C;
  for (int gi = 0, at = n; gi < static_cast<int>(gens.size()); ++gi) {
    const Generator& g = gens[static_cast<size_t>(gi)];
    const int goff = offset[static_cast<size_t>(gi)];
    const SignalInput& in = set.inputs[static_cast<size_t>(g.input)];
    if (g.d > 0) {
      for (int j = 0; j + 1 < g.d; ++j) out.F(at + j, at + j + 1) = 1.0;
      for (int j = 0; j < g.d; ++j) out.F(at + g.d - 1, at + j) = -g.den[static_cast<size_t>(j)];
      out.G(at + g.d - 1, g.source) = 1.0;
    }
    for (int o = 0; o < ny; ++o) {
      double mag = 0;
      for (int j = 0; j < g.states(); ++j) mag = std::max(mag, scale_xi(o, goff + j));
      bool walk = false;
      // An output that reads states only through a filter whose zeros at s = 0 cancel the
      // generator's integrators (a weight's high-pass, docs/weightings.md) has every term of its
      // row at rounding level: the scale is then that of its row against the largest state the
      // generator drives, not the rounding itself.
      if (g.states() > 0 && n > 0)
        mag =
            std::max(mag, L.C.row(o).cwiseAbs().maxCoeff() * T.middleCols(goff, g.states()).cwiseAbs().maxCoeff() +
                              L.D.row(o).cwiseAbs().maxCoeff() * Cu.middleCols(goff, g.states()).cwiseAbs().maxCoeff());
      for (int j = 0; j < g.r; ++j)
        if (std::fabs(Hxi(o, goff + j)) > 1e-9 * mag) walk = true;
      if (walk && r.refused[static_cast<size_t>(o)].empty())
        r.refused[static_cast<size_t>(o)] = "it sees the integral of input '" + in.name + "' (white " +
                                            quantity_word(in.quantity) +
                                            "): a random walk with no stationary variance (a relative motion has one)";
      for (int j = 0; j < g.d; ++j) out.H(o, at + j) = Hxi(o, goff + g.r + j);
    }
    at += g.d;
  }
  for (int o = 0; o < ny; ++o)
    for (int c = 0; c < M; ++c)
      if (std::fabs(J(o, c)) > 0 && r.refused[static_cast<size_t>(o)].empty())
        r.refused[static_cast<size_t>(o)] =
            "it depends directly on white noise (" + out.sources[static_cast<size_t>(c)].name + "): infinite variance";
  return out;
}

}  // namespace

std::vector<std::string> nonstationary_outputs(const Model& model, const std::vector<double>& p, const RoadSpec& road,
                                               const InputSet& inputs) {
  Plan pl = plan(model, p, road, inputs);
  if (pl.r.refused.empty()) pl.r.refused.assign(static_cast<size_t>(model.n_outputs()), "");
  if (!pl.ok && pl.r.status == Status::Unstable)
    for (std::string& s : pl.r.refused) s = pl.r.message;
  return pl.r.refused;
}

RmsResult rms_signals_covariance(const Model& model, const std::vector<double>& p, const RoadSpec& road,
                                 const InputSet& inputs) {
  Plan pl = plan(model, p, road, inputs);
  RmsResult r = pl.r;
  const int ny = model.n_outputs();
  if (!pl.ok) {
    r.rms.assign(static_cast<size_t>(ny), kNaN);
    return r;
  }
  const int M = static_cast<int>(pl.sources.size());
  r.rms.assign(static_cast<size_t>(ny), 0.0);
  r.input_variance.assign(static_cast<size_t>(M), std::vector<double>(static_cast<size_t>(ny), 0.0));
  // The reduced system is stable by construction; each source's variances come from the trusted
  // solve every covariance route uses (residual in extended precision, a correction solve,
  // refinement when needed; lyapunov_trust.hpp): a variance it cannot bound to its tolerance is
  // refused with the reason, never printed.
  std::vector<VarianceTerm> terms;
  std::vector<char> skip(static_cast<size_t>(ny), 0);
  for (int o = 0; o < ny; ++o) {
    std::vector<double> h(static_cast<size_t>(pl.H.cols()));
    for (int j = 0; j < pl.H.cols(); ++j) h[static_cast<size_t>(j)] = pl.H(o, j);
    terms.push_back({o, 1.0, h, h});
    skip[static_cast<size_t>(o)] = !r.refused[static_cast<size_t>(o)].empty();
  }
  for (int c = 0; c < M; ++c) {
    const Mat G = std::sqrt(pl.sources[static_cast<size_t>(c)].intensity) * pl.G.col(c);
    Eigen::VectorXd var;
    std::vector<char> ok;
    std::string why;
    if (!trusted_variances(pl.F, G, ny, terms, skip, var, ok, why)) {
      r.status = Status::Unsupported;
      r.reason = "ill-conditioned";
      r.message = "the reduced system of the stochastic inputs (" + pl.sources[static_cast<size_t>(c)].name +
                  ") has no trusted stationary covariance: " + why;
      r.rms.assign(static_cast<size_t>(ny), kNaN);
      return r;
    }
    for (int o = 0; o < ny; ++o) {
      if (skip[static_cast<size_t>(o)]) continue;
      if (!ok[static_cast<size_t>(o)]) {
        // Refused below, with the reason, like a non-stationary output.
        r.refused[static_cast<size_t>(o)] =
            "its variance under " + pl.sources[static_cast<size_t>(c)].name + " cannot be trusted: " + why;
        skip[static_cast<size_t>(o)] = 1;
        continue;
      }
      const double v = std::max(var(o), 0.0);
      r.input_variance[static_cast<size_t>(c)][static_cast<size_t>(o)] = v;
      r.rms[static_cast<size_t>(o)] += v;
    }
  }
  bool refused_any = false;
  for (int o = 0; o < ny; ++o) {
    double& v = r.rms[static_cast<size_t>(o)];
    v = std::sqrt(v);
    if (!r.refused[static_cast<size_t>(o)].empty()) {
      v = kNaN;
      refused_any = true;
      for (auto& iv : r.input_variance) iv[static_cast<size_t>(o)] = kNaN;
    }
  }
  if (!refused_any) r.refused.clear();
  if (inputs.any_deterministic())
    r.notes.push_back(
        "the deterministic inputs are not stationary processes: the RMS is under the stochastic inputs "
        "alone ('isd simulate' runs them all)");
  return r;
}

}  // namespace isd::sim
