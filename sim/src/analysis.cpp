// Stationary RMS under the random road (docs/analysis.md): exact covariance of the linearisation,
// Gaussian equivalent linearisation, and fixed-step RK4 simulation (scalar and batched).
//
// All three see the road through the augmented state z = [x; q] with q̇ = −a q + g w. When the
// dynamics use q̇ (input_order 1) the white noise enters f through B's q̇ column:
//   ẋ = A x + B₀ q + B₁ q̇ = A x + (B₀ − a B₁) q + g B₁ w.
#include "isd/sim/analysis.h"

#include "road_step.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace isd::sim {

// ------------------------------------------------------------------------------------------------
// Names
// ------------------------------------------------------------------------------------------------
const char* to_string(Status s) {
  switch (s) {
    case Status::Ok: return "ok";
    case Status::Inadmissible: return "inadmissible";
    case Status::Unstable: return "unstable";
    case Status::Diverged: return "diverged";
    case Status::Unsupported: return "unsupported";
  }
  return "unknown";
}

RmsMethod parse_rms_method(const std::string& name) {
  if (name == "covariance") return RmsMethod::Covariance;
  if (name == "simulation") return RmsMethod::Simulation;
  if (name == "equivalent-linearization" || name == "equivalent_linearization")
    return RmsMethod::EquivalentLinearization;
  throw std::invalid_argument("unknown RMS method '" + name +
                              "' (expected covariance, simulation or equivalent-linearization)");
}

const char* to_string(RmsMethod m) {
  switch (m) {
    case RmsMethod::Covariance: return "covariance";
    case RmsMethod::Simulation: return "simulation";
    case RmsMethod::EquivalentLinearization: return "equivalent-linearization";
  }
  return "unknown";
}

// ------------------------------------------------------------------------------------------------
// Student's t quantile
// ------------------------------------------------------------------------------------------------
namespace {
constexpr double kPi = 3.14159265358979323846;

// A(t|ν) = P(|T| < t) written in θ = atan(t/√ν) (Abramowitz & Stegun 26.7.3, 26.7.4).
double student_two_sided(double theta, int nu) {
  const double s = std::sin(theta), c = std::cos(theta), c2 = c * c;
  if (nu % 2 == 0) {
    double term = 1.0, sum = 1.0;
    for (int k = 2; k <= nu - 2; k += 2) {
      term *= static_cast<double>(k - 1) / k * c2;
      sum += term;
    }
    return s * sum;
  }
  if (nu == 1) return 2.0 * theta / kPi;
  double term = c, sum = c;
  for (int k = 3; k <= nu - 2; k += 2) {
    term *= static_cast<double>(k - 1) / k * c2;
    sum += term;
  }
  return 2.0 / kPi * (theta + s * sum);
}
}  // namespace

double student_t_quantile(double prob, int dof) {
  if (dof < 1) throw std::invalid_argument("student_t_quantile: dof must be >= 1");
  if (!(prob > 0 && prob < 1)) throw std::invalid_argument("student_t_quantile: prob must be in (0, 1)");
  if (prob == 0.5) return 0.0;
  const double target = std::fabs(2.0 * prob - 1.0);
  double lo = 0.0, hi = kPi / 2;  // A is increasing in θ on [0, π/2)
  for (int it = 0; it < 200 && hi - lo > 1e-17; ++it) {
    const double mid = 0.5 * (lo + hi);
    (student_two_sided(mid, dof) < target ? lo : hi) = mid;
  }
  const double t = std::sqrt(static_cast<double>(dof)) * std::tan(0.5 * (lo + hi));
  return prob > 0.5 ? t : -t;
}

namespace {

// ------------------------------------------------------------------------------------------------
// Shared checks and scratch space
// ------------------------------------------------------------------------------------------------

/// Per-thread work arrays: resize() keeps capacity, so repeated evaluations do not allocate.
struct Scratch {
  std::vector<double> cache, A, B, C, D, jx, ju, ojx, oju;
  std::vector<double> dA, dB, dC, dD;  // linear_p: the covariance gradient
};
Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

void check_sizes(const Model& model, const std::vector<double>& p) {
  if (!model.valid()) throw std::invalid_argument("isd::sim: no model");
  if (static_cast<int>(p.size()) != model.n_params())
    throw std::invalid_argument("model '" + model.name() + "' takes " + std::to_string(model.n_params()) +
                                " parameters, got " + std::to_string(p.size()));
}

RmsResult failure(RmsMethod method, Status status, std::string message) {
  RmsResult r;
  r.method = method;
  r.status = status;
  r.message = std::move(message);
  return r;
}

/// Unsupported when the dynamics need q̈: the road velocity already contains white noise, so its
/// derivative is not a function (not even a generalised process with finite variance).
bool road_order_supported(const Model& model, RmsMethod method, RmsResult& out) {
  if (model->input_order >= 2) {
    out = failure(method, Status::Unsupported,
                  "model '" + model.name() +
                      "' uses the road acceleration q'' in its dynamics; under the filtered-white-noise road q' "
                      "contains white noise, so q'' is not defined");
    return false;
  }
  return true;
}

/// Runs prepare() into `cache`; on refusal fills `out` with Inadmissible and the model's reason.
bool prepare_into(const Model& model, const double* p, double* cache, RmsMethod method, RmsResult& out) {
  const int code = model->prepare(p, cache);
  if (code == 0) return true;
  const std::string why = (code > 0 && code <= model->n_reasons) ? model->reasons[code - 1] : "unknown reason";
  out = failure(method, Status::Inadmissible, "design not admissible for '" + model.name() + "': " + why);
  return false;
}

/// Outputs that use q̇ (or q̈) directly are white noise under this road: infinite RMS, with a note.
void mark_white_outputs(const Model& model, const double* D, RmsResult& r) {
  for (int o = 0; o < model.n_outputs(); ++o) {
    const bool uses_rate = model->output_input_order[o] >= 1 || (D != nullptr && (D[o * 3 + 1] != 0 || D[o * 3 + 2] != 0));
    if (!uses_rate) continue;
    r.rms[o] = std::numeric_limits<double>::infinity();
    if (!r.ci95.empty()) r.ci95[o] = std::numeric_limits<double>::infinity();
    r.notes.push_back(std::string(model->output_names[o]) +
                      " depends directly on the road velocity, which contains white noise: infinite RMS");
  }
}

std::string format_complex(std::complex<double> z) {
  std::ostringstream os;
  os.precision(6);
  os << z.real() << (z.imag() < 0 ? " - " : " + ") << std::fabs(z.imag()) << "i";
  return os.str();
}

// ------------------------------------------------------------------------------------------------
// Linear algebra on small matrices. MaxN = 12 keeps everything on the stack (the 6-state augmented
// series model needs 6); larger models take the heap path (MaxN = Dynamic).
// ------------------------------------------------------------------------------------------------
constexpr int kStackMax = 12;

template <int MaxN>
struct LA {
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
  static void augment(int n, int ny, const double* A, const double* B, const double* C, const double* D,
                      double a, double g, int input_order, Aug& out) {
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
    if (bad.real() < 0) msg = std::string(what) + " of '" + model.name() +
                              "' is numerically marginal: the Lyapunov equation has no positive definite solution "
                              "(rightmost eigenvalue " + format_complex(bad) + ")";
    out = failure(method, Status::Unstable, msg);
    return false;
  }

  static void output_rms(const Aug& aug, const Mat& P, RmsResult& r) {
    for (int o = 0; o < aug.C.rows(); ++o) {
      const double var = aug.C.row(o) * P * aug.C.row(o).transpose();
      r.rms[o] = std::sqrt(std::max(var, 0.0));
    }
  }

  /// The linearisation at p, augmented with the road filter, its stationary covariance P and the
  /// output RMS in r (false, with r the failure, when it has none). F: keep the factorisation.
  static bool stationary(const Model& model, const double* p, const double* cache, const RoadSpec& road, Aug& aug,
                         Mat& P, RmsResult& r, LyapunovFactor* F = nullptr) {
    const int n = model.n_states(), ny = model.n_outputs();
    Scratch& s = scratch();
    s.A.resize(static_cast<size_t>(n * n));
    s.B.resize(static_cast<size_t>(n * 3));
    s.C.resize(static_cast<size_t>(ny * n));
    s.D.resize(static_cast<size_t>(ny * 3));
    model->linear(p, cache, s.A.data(), s.B.data(), s.C.data(), s.D.data());
    augment(n, ny, s.A.data(), s.B.data(), s.C.data(), s.D.data(), road.pole(), road.gain(), model->input_order, aug);
    r.method = RmsMethod::Covariance;
    if (!solve_stationary(model, aug, r.method, "the linearisation", P, r, F)) return false;
    r.rms.resize(static_cast<size_t>(ny));
    output_rms(aug, P, r);
    mark_white_outputs(model, s.D.data(), r);
    return true;
  }

  static RmsResult covariance(const Model& model, const double* p, const double* cache, const RoadSpec& road) {
    Aug aug;
    Mat P;
    RmsResult r;
    stationary(model, p, cache, road, aug, P, r);
    return r;
  }

  /// covariance() and the derivatives of its RMS values with respect to the parameters `wrt`:
  /// differentiating A P + P Aᵀ + b bᵀ = 0 (augmented system) by p_k gives
  ///   A dP + dP Aᵀ + (dA P + P dAᵀ + db bᵀ + b dbᵀ) = 0,
  /// one more solve with the factorisation of the first; then d var_o = 2 dc_o P c_oᵀ + c_o dP c_oᵀ
  /// and d rms_o = d var_o / (2 rms_o). The RMS values are covariance()'s, bit for bit (same calls).
  static RmsGradient covariance_gradient(const Model& model, const double* p, const double* cache,
                                         const RoadSpec& road, const std::vector<int>& wrt) {
    const int n = model.n_states(), ny = model.n_outputs(), np = model.n_params();
    const int nw = static_cast<int>(wrt.size());
    RmsGradient out;
    RmsResult& r = out.value;
    Aug aug;
    Mat P;
    LyapunovFactor F;
    if (!stationary(model, p, cache, road, aug, P, r, &F)) return out;
    Scratch& s = scratch();

    s.dA.resize(static_cast<size_t>(np * n * n));
    s.dB.resize(static_cast<size_t>(np * n * 3));
    s.dC.resize(static_cast<size_t>(np * ny * n));
    s.dD.resize(static_cast<size_t>(np * ny * 3));
    model->linear_p(p, cache, s.dA.data(), s.dB.data(), s.dC.data(), s.dD.data());
    out.d_rms.assign(static_cast<size_t>(ny * nw), std::numeric_limits<double>::quiet_NaN());
    // Plain loops on the packed unknowns: at these sizes (m = 6) Eigen's dynamic-size products
    // cost more than the arithmetic. The derivative of the augmented system (the road filter's
    // own entries −a and g do not depend on p):
    //   dA_aug = [dA, dB₀ − a dB₁; 0, 0],  db = [g dB₁; 0],  dc_o = [dC_o, dD_o0].
    const int m = n + 1, N = F.N;
    const double a = road.pole(), g = road.gain();
    const bool rate = model->input_order >= 1;
    std::vector<double> dAz(static_cast<size_t>(m * m), 0.0), db(static_cast<size_t>(m), 0.0),
        DP(static_cast<size_t>(m * m)), rhs(static_cast<size_t>(N)), Pc(static_cast<size_t>(ny * m));
    for (int o = 0; o < ny; ++o)  // P c_oᵀ, shared by every parameter
      for (int i = 0; i < m; ++i) {
        double acc = 0;
        for (int j = 0; j < m; ++j) acc += P(i, j) * aug.C(o, j);
        Pc[static_cast<size_t>(o * m + i)] = acc;
      }
    for (int w = 0; w < nw; ++w) {
      const int k = wrt[static_cast<size_t>(w)];
      const double* dA = s.dA.data() + static_cast<size_t>(k * n * n);
      const double* dB = s.dB.data() + static_cast<size_t>(k * n * 3);
      const double* dC = s.dC.data() + static_cast<size_t>(k * ny * n);
      const double* dD = s.dD.data() + static_cast<size_t>(k * ny * 3);
      bool finite = true;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) dAz[static_cast<size_t>(i * m + j)] = dA[i * n + j];
        dAz[static_cast<size_t>(i * m + n)] = dB[i * 3] - (rate ? a * dB[i * 3 + 1] : 0.0);
        db[static_cast<size_t>(i)] = rate ? g * dB[i * 3 + 1] : 0.0;
      }
      for (double v : dAz) finite = finite && std::isfinite(v);
      for (double v : db) finite = finite && std::isfinite(v);
      for (int i = 0; i < ny * n; ++i) finite = finite && std::isfinite(dC[i]);
      for (int i = 0; i < ny * 3; ++i) finite = finite && std::isfinite(dD[i]);
      if (!finite) {
        r = failure(r.method, Status::Inadmissible,
                    "design not admissible for '" + model.name() + "': a derivative of the linearisation by " +
                        model->param_names[k] + " is not finite");
        out.d_rms.clear();
        return out;
      }
      // −(dA_aug P + P dA_augᵀ + db bᵀ + b dbᵀ), packed in lyapunov()'s order (rows n of dA_aug are 0).
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < m; ++j) {
          double acc = 0;
          for (int l = 0; l < m; ++l) acc += dAz[static_cast<size_t>(i * m + l)] * P(l, j);
          DP[static_cast<size_t>(i * m + j)] = acc;
        }
      for (int j = 0; j < m; ++j) DP[static_cast<size_t>(n * m + j)] = 0.0;
      for (int i = 0, q = 0; i < m; ++i)
        for (int j = i; j < m; ++j, ++q)
          rhs[static_cast<size_t>(q)] = -(DP[static_cast<size_t>(i * m + j)] + DP[static_cast<size_t>(j * m + i)] +
                                          db[static_cast<size_t>(i)] * aug.b(j) + aug.b(i) * db[static_cast<size_t>(j)]);
      if (!F.solve_packed(rhs.data())) {
        r = failure(r.method, Status::Unstable,
                    "the covariance sensitivity of '" + model.name() + "' by " + model->param_names[k] +
                        " is not finite (the Lyapunov operator is numerically singular)");
        out.d_rms.clear();
        return out;
      }
      for (int o = 0; o < ny; ++o) {
        const double rms = r.rms[static_cast<size_t>(o)];
        if (!(rms > 0) || !std::isfinite(rms)) continue;  // not differentiable: stays NaN
        // d var = 2 dc P cᵀ + c dP cᵀ, dP symmetric and packed.
        double dcPc = dD[o * 3] * Pc[static_cast<size_t>(o * m + n)];
        for (int j = 0; j < n; ++j) dcPc += dC[o * n + j] * Pc[static_cast<size_t>(o * m + j)];
        double cdPc = 0;
        for (int i = 0, q = 0; i < m; ++i)
          for (int j = i; j < m; ++j, ++q)
            cdPc += (i == j ? 1.0 : 2.0) * aug.C(o, i) * aug.C(o, j) * rhs[static_cast<size_t>(q)];
        out.d_rms[static_cast<size_t>(o * nw + w)] = (2.0 * dcPc + cdPc) / (2.0 * rms);
      }
    }
    return out;
  }

  /// Gaussian statistical linearisation: with z ~ N(0, P), A_eq = E[∂f/∂x], B_eq = E[∂f/∂u],
  /// C_eq = E[∂h/∂x], D_eq = E[∂h/∂u], by the 2m-point rule z = ±√m S e_i (S Sᵀ = P): it matches the
  /// first three moments of N(0, P), so it is exact for Jacobians that are quadratic in z (cubic
  /// forces). Iterate P ← lyap(A_eq(P)) from the linearisation about 0 until P stops changing.
  static RmsResult equivalent(const Model& model, const double* p, const double* cache, const RoadSpec& road,
                              const EqlOptions& opt) {
    const RmsMethod method = RmsMethod::EquivalentLinearization;
    const int n = model.n_states(), ny = model.n_outputs(), m = n + 1;
    const double a = road.pole(), g = road.gain();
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
    augment(n, ny, s.A.data(), s.B.data(), s.C.data(), s.D.data(), a, g, model->input_order, aug);
    RmsResult r;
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
      for (int col = 0; col < m; ++col)
        for (double sign : {1.0, -1.0}) {
          for (int j = 0; j < n; ++j) x[static_cast<size_t>(j)] = sign * spread * S(j, col);
          const double q = sign * spread * S(n, col);
          const double u[ISD_N_INPUTS] = {q, -a * q, 0.0};  // q̇ at its conditional mean given q
          model->jac_x(p, cache, x.data(), u, s.jx.data());
          model->jac_u(p, cache, x.data(), u, s.ju.data());
          model->out_jac_x(p, cache, x.data(), u, s.ojx.data());
          model->out_jac_u(p, cache, x.data(), u, s.oju.data());
          for (size_t k = 0; k < s.A.size(); ++k) s.A[k] += w * s.jx[k];
          for (size_t k = 0; k < s.B.size(); ++k) s.B[k] += w * s.ju[k];
          for (size_t k = 0; k < s.C.size(); ++k) s.C[k] += w * s.ojx[k];
          for (size_t k = 0; k < s.D.size(); ++k) s.D[k] += w * s.oju[k];
        }
      augment(n, ny, s.A.data(), s.B.data(), s.C.data(), s.D.data(), a, g, model->input_order, aug);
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

template <class Fn>
auto with_linear_algebra(const Model& model, Fn&& fn) {
  if (model.n_states() + 1 <= kStackMax && model.n_outputs() <= kStackMax) return fn(LA<kStackMax>{});
  return fn(LA<Eigen::Dynamic>{});
}

// ------------------------------------------------------------------------------------------------
// Simulation
// ------------------------------------------------------------------------------------------------

/// Step counts and constants of one simulation run, checked once.
struct SimPlan {
  double a, g, h, wscale, q0;
  std::uint64_t transient, samples;
  int batches;
};

bool plan_simulation(const Model& model, const RoadSpec& road, const SimOptions& o, SimPlan& plan, RmsResult& out) {
  if (!(o.dt_s > 0) || !(o.duration_s > 0) || !(o.transient_s >= 0) || !std::isfinite(o.duration_s) ||
      !std::isfinite(o.transient_s))
    throw std::invalid_argument("simulation: dt and duration must be positive and the transient non-negative");
  if (o.batches < 2) throw std::invalid_argument("simulation: batches must be >= 2 for a confidence interval");
  if (!(o.blowup > 0)) throw std::invalid_argument("simulation: blowup must be positive");
  plan.a = road.pole();
  plan.g = road.gain();
  plan.h = o.dt_s;
  plan.wscale = 1.0 / std::sqrt(o.dt_s);
  const double steps_transient = std::round(o.transient_s / o.dt_s), steps = std::round(o.duration_s / o.dt_s);
  if (steps + steps_transient > static_cast<double>(o.max_steps)) {
    std::ostringstream os;
    os << "simulation of '" << model.name() << "' needs " << steps + steps_transient
       << " RK4 steps (transient + duration at dt = " << o.dt_s << " s), over the step budget max_steps = "
       << o.max_steps;
    out = failure(RmsMethod::Simulation, Status::Unsupported, os.str());
    return false;
  }
  plan.transient = static_cast<std::uint64_t>(steps_transient);
  plan.samples = static_cast<std::uint64_t>(steps);
  if (plan.samples < static_cast<std::uint64_t>(o.batches))
    throw std::invalid_argument("simulation: duration/dt gives fewer samples than batches");
  plan.batches = o.batches;
  NormalSource init(o.seed + detail::kInitialStateStream);
  plan.q0 = std::sqrt(road.stationary_variance()) * init();
  return true;
}

/// RMS and batch-means 95 % half-width from per-batch sums of y². Batch b holds samples
/// [b·N/B, (b+1)·N/B). The mean squares m_b of the B batches are treated as independent (each batch
/// spans many correlation times), so the half-width on the mean square is t₀.₉₇₅,B−1 · s_m / √B and
/// on the RMS, by the delta method, that divided by 2·RMS.
void finish_rms(const double* bsum, std::uint64_t N, int B, double tq, double& rms, double& ci) {
  double total = 0, mean_b = 0;
  for (int b = 0; b < B; ++b) {
    const std::uint64_t lo = N * static_cast<std::uint64_t>(b) / static_cast<std::uint64_t>(B);
    const std::uint64_t hi = N * static_cast<std::uint64_t>(b + 1) / static_cast<std::uint64_t>(B);
    total += bsum[b];
    mean_b += bsum[b] / static_cast<double>(hi - lo);
  }
  mean_b /= B;
  double ss = 0;
  for (int b = 0; b < B; ++b) {
    const std::uint64_t lo = N * static_cast<std::uint64_t>(b) / static_cast<std::uint64_t>(B);
    const std::uint64_t hi = N * static_cast<std::uint64_t>(b + 1) / static_cast<std::uint64_t>(B);
    const double d = bsum[b] / static_cast<double>(hi - lo) - mean_b;
    ss += d * d;
  }
  rms = std::sqrt(total / static_cast<double>(N));
  const double hw_ms = tq * std::sqrt(ss / (B - 1)) / std::sqrt(static_cast<double>(B));
  ci = rms > 0 ? hw_ms / (2.0 * rms) : 0.0;
}

std::string state_name(const Model& model, int j) {
  return j < model.n_states() ? std::string(model->state_names[j]) : std::string("q (road)");
}

std::string divergence_message(const Model& model, int j, double value, double t, double transient) {
  std::ostringstream os;
  os << "simulation of '" << model.name() << "' diverged: state " << state_name(model, j) << " = " << value
     << " at t = " << t << " s";
  if (t <= transient) os << " (within the " << transient << " s transient)";
  return os.str();
}

constexpr std::size_t kNoiseBlock = 2048;

/// Storage for N states (N > 0: on the stack) or a run-time count (N = 0).
template <int N, int Width>
struct StateBuf {
  double v[N * Width];
  explicit StateBuf(int) {}
  double* data() { return v; }
};
template <int Width>
struct StateBuf<0, Width> {
  std::vector<double> v;
  explicit StateBuf(int n) : v(static_cast<size_t>(n) * Width) {}
  double* data() { return v.data(); }
};

struct Recorder {
  int decimate = 1;
  TimeHistory* th = nullptr;
};

/// One trajectory. bsum[o·B + b] accumulates y_o² of batch b. Returns false on divergence (message set).
template <int N>
bool run_scalar(const Model& model, const double* cache, const SimPlan& P, double blowup, std::uint64_t seed,
                std::vector<double>& bsum, std::string& message, Recorder* rec) {
  const int n = N > 0 ? N : model.n_states();
  const int ny = model.n_outputs();
  const auto rhs = model->rhs;
  const auto outputs = model->outputs;
  StateBuf<N, 6> buf(n);
  double* x = buf.data();
  double *k1 = x + n, *k2 = x + 2 * n, *k3 = x + 3 * n, *k4 = x + 4 * n, *xt = x + 5 * n;
  std::fill(x, x + n, 0.0);
  std::vector<double> y(static_cast<size_t>(ny));
  NormalSource src(seed);
  const double h = P.h, h2 = 0.5 * h, h6 = h / 6.0;
  const std::uint64_t total = P.transient + P.samples;
  const std::uint64_t B = static_cast<std::uint64_t>(P.batches);
  std::uint64_t batch = 0, next_boundary = P.samples / B;
  double q = P.q0;
  detail::RoadStages st;
  for (std::uint64_t i = 0; i < total; ++i) {
    detail::road_rk4(P.a, P.g * (P.wscale * src()), h, q, st);
    if (i >= P.transient) {
      const std::uint64_t k = i - P.transient;
      if (k == next_boundary) {
        ++batch;
        next_boundary = P.samples * (batch + 1) / B;
      }
      const double u[ISD_N_INPUTS] = {st.q[0], st.qd[0], 0.0};
      outputs(cache, x, u, y.data());
      double* bs = bsum.data() + batch;
      for (int o = 0; o < ny; ++o) bs[o * P.batches] += y[o] * y[o];
      if (rec != nullptr && k % static_cast<std::uint64_t>(rec->decimate) == 0) {
        rec->th->t.push_back(static_cast<double>(k) * h);
        rec->th->q.push_back(st.q[0]);
        for (int o = 0; o < ny; ++o) rec->th->y[o].push_back(y[o]);
      }
    }
    {
      const double u[ISD_N_INPUTS] = {st.q[0], st.qd[0], 0.0};
      rhs(cache, x, u, k1);
    }
    for (int j = 0; j < n; ++j) xt[j] = x[j] + h2 * k1[j];
    {
      const double u[ISD_N_INPUTS] = {st.q[1], st.qd[1], 0.0};
      rhs(cache, xt, u, k2);
    }
    for (int j = 0; j < n; ++j) xt[j] = x[j] + h2 * k2[j];
    {
      const double u[ISD_N_INPUTS] = {st.q[2], st.qd[2], 0.0};
      rhs(cache, xt, u, k3);
    }
    for (int j = 0; j < n; ++j) xt[j] = x[j] + h * k3[j];
    {
      const double u[ISD_N_INPUTS] = {st.q[3], st.qd[3], 0.0};
      rhs(cache, xt, u, k4);
    }
    bool bad = false;
    for (int j = 0; j < n; ++j) {
      x[j] += h6 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
      bad |= !(std::fabs(x[j]) <= blowup);  // also catches NaN
    }
    q = st.q_next;
    if (bad || !(std::fabs(q) <= blowup)) {
      int j = 0;
      while (j < n && std::fabs(x[j]) <= blowup) ++j;
      message = divergence_message(model, j, j < n ? x[j] : q, static_cast<double>(i + 1) * h,
                                   static_cast<double>(P.transient) * h);
      return false;
    }
  }
  return true;
}

/// The result of one trajectory from its per-batch sums bsum[o·B + b].
RmsResult finish_scalar(const Model& model, const SimPlan& P, const std::vector<double>& bsum) {
  const int ny = model.n_outputs();
  RmsResult r;
  r.method = RmsMethod::Simulation;
  r.rms.resize(static_cast<size_t>(ny));
  r.ci95.resize(static_cast<size_t>(ny));
  const double tq = student_t_quantile(0.975, P.batches - 1);
  for (int oi = 0; oi < ny; ++oi)
    finish_rms(bsum.data() + static_cast<size_t>(oi) * static_cast<size_t>(P.batches), P.samples, P.batches, tq,
               r.rms[static_cast<size_t>(oi)], r.ci95[static_cast<size_t>(oi)]);
  mark_white_outputs(model, nullptr, r);
  return r;
}

RmsResult run_scalar_dispatch(const Model& model, const double* cache, const SimPlan& P, const SimOptions& o,
                              Recorder* rec) {
  const int ny = model.n_outputs();
  std::vector<double> bsum(static_cast<size_t>(ny) * static_cast<size_t>(P.batches), 0.0);
  std::string msg;
  bool ok;
  switch (model.n_states()) {
    case 1: ok = run_scalar<1>(model, cache, P, o.blowup, o.seed, bsum, msg, rec); break;
    case 2: ok = run_scalar<2>(model, cache, P, o.blowup, o.seed, bsum, msg, rec); break;
    case 3: ok = run_scalar<3>(model, cache, P, o.blowup, o.seed, bsum, msg, rec); break;
    case 4: ok = run_scalar<4>(model, cache, P, o.blowup, o.seed, bsum, msg, rec); break;
    case 5: ok = run_scalar<5>(model, cache, P, o.blowup, o.seed, bsum, msg, rec); break;
    case 6: ok = run_scalar<6>(model, cache, P, o.blowup, o.seed, bsum, msg, rec); break;
    case 7: ok = run_scalar<7>(model, cache, P, o.blowup, o.seed, bsum, msg, rec); break;
    case 8: ok = run_scalar<8>(model, cache, P, o.blowup, o.seed, bsum, msg, rec); break;
    default: ok = run_scalar<0>(model, cache, P, o.blowup, o.seed, bsum, msg, rec); break;
  }
  if (!ok) return failure(RmsMethod::Simulation, Status::Diverged, msg);
  return finish_scalar(model, P, bsum);
}

constexpr std::size_t kChunk = 64;

/// `cnt` trajectories on one road, structure of arrays: x[j·cnt + i]. Members that diverge get a
/// message, are zeroed and masked; the others go on, with exactly the arithmetic of run_scalar.
template <int N>
void run_batch(const Model& model, const double* cache, std::size_t cnt, const SimPlan& P, double blowup,
               std::uint64_t seed, std::vector<double>& bsum, std::vector<std::string>& message,
               std::vector<char>& alive) {
  const int n = N > 0 ? N : model.n_states();
  const int ny = model.n_outputs();
  const auto rhs = model->rhs_batch;
  const auto outputs = model->outputs_batch;
  const size_t nc = static_cast<size_t>(n) * cnt;
  std::vector<double> mem(6 * nc + static_cast<size_t>(ny) * cnt + 3 * cnt, 0.0);
  double* x = mem.data();
  double *k1 = x + nc, *k2 = x + 2 * nc, *k3 = x + 3 * nc, *k4 = x + 4 * nc, *xt = x + 5 * nc;
  double* y = x + 6 * nc;
  double* u = y + static_cast<size_t>(ny) * cnt;
  double noise[kNoiseBlock];
  NormalSource src(seed);
  const double h = P.h, h2 = 0.5 * h, h6 = h / 6.0;
  const std::uint64_t total = P.transient + P.samples;
  const std::uint64_t B = static_cast<std::uint64_t>(P.batches);
  std::uint64_t batch = 0, next_boundary = P.samples / B;
  double q = P.q0;
  detail::RoadStages st;
  std::size_t pos = kNoiseBlock;
  auto set_u = [&](int stage) {
    std::fill(u, u + cnt, st.q[stage]);
    std::fill(u + cnt, u + 2 * cnt, st.qd[stage]);
  };
  for (std::uint64_t i = 0; i < total; ++i) {
    if (pos == kNoiseBlock) {
      src.fill(noise, kNoiseBlock, P.wscale);
      pos = 0;
    }
    detail::road_rk4(P.a, P.g * noise[pos++], h, q, st);
    set_u(0);
    if (i >= P.transient) {
      const std::uint64_t k = i - P.transient;
      if (k == next_boundary) {
        ++batch;
        next_boundary = P.samples * (batch + 1) / B;
      }
      outputs(cnt, cache, x, u, y);
      for (size_t m = 0; m < cnt; ++m) {
        if (!alive[m]) continue;
        double* bs = bsum.data() + m * static_cast<size_t>(ny) * B + batch;
        for (int o = 0; o < ny; ++o) bs[o * P.batches] += y[static_cast<size_t>(o) * cnt + m] * y[static_cast<size_t>(o) * cnt + m];
      }
    }
    rhs(cnt, cache, x, u, k1);
    for (size_t j = 0; j < nc; ++j) xt[j] = x[j] + h2 * k1[j];
    set_u(1);
    rhs(cnt, cache, xt, u, k2);
    for (size_t j = 0; j < nc; ++j) xt[j] = x[j] + h2 * k2[j];
    set_u(2);
    rhs(cnt, cache, xt, u, k3);
    for (size_t j = 0; j < nc; ++j) xt[j] = x[j] + h * k3[j];
    set_u(3);
    rhs(cnt, cache, xt, u, k4);
    bool bad = false;
    for (size_t j = 0; j < nc; ++j) {
      x[j] += h6 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
      bad |= !(std::fabs(x[j]) <= blowup);
    }
    q = st.q_next;
    if (!(std::fabs(q) <= blowup)) {  // cannot happen for a validated road; kept for symmetry with run_scalar
      for (size_t m = 0; m < cnt; ++m)
        if (alive[m]) {
          alive[m] = 0;
          message[m] = divergence_message(model, n, q, static_cast<double>(i + 1) * h, static_cast<double>(P.transient) * h);
        }
      return;
    }
    if (bad) {
      for (size_t m = 0; m < cnt; ++m) {
        if (!alive[m]) continue;
        int j = 0;
        while (j < n && std::fabs(x[static_cast<size_t>(j) * cnt + m]) <= blowup) ++j;
        if (j == n) continue;
        alive[m] = 0;
        message[m] = divergence_message(model, j, x[static_cast<size_t>(j) * cnt + m], static_cast<double>(i + 1) * h,
                                        static_cast<double>(P.transient) * h);
        for (int jj = 0; jj < n; ++jj) x[static_cast<size_t>(jj) * cnt + m] = 0.0;  // masked from here on
      }
    }
  }
}


// ------------------------------------------------------------------------------------------------
// Fused kernels (isd_model::simulate_road / simulate_road_batch, when the model provides them).
// The noise is drawn in blocks with NormalSource::fill (the same sequence as one src() a step), and
// each block is cut at the end of the transient and at the batch boundaries, so that one kernel
// call accumulates into exactly one batch. The kernel adds y² in step order from 0 for each batch,
// as the generic loops do, so the batch sums see the same additions.
// ------------------------------------------------------------------------------------------------
constexpr std::size_t kFusedBlock = 1024;

/// Cuts the steps [i, i + len) of a noise block into segments that lie in one phase (transient, or
/// one batch of the recorded part). `fn(seg_begin, seg_len, batch_or_-1)`; fn returns false to stop.
/// Calls `flush(batch)` after the last step of each batch.
template <class Fn, class Flush>
bool for_segments(const SimPlan& P, std::uint64_t i, std::uint64_t len, std::uint64_t& batch, Fn&& fn, Flush&& flush) {
  const std::uint64_t B = static_cast<std::uint64_t>(P.batches);
  std::uint64_t off = 0;
  while (off < len) {
    const std::uint64_t at = i + off;
    std::uint64_t seg = len - off;
    long rec_batch = -1;
    std::uint64_t end_of_batch = 0;
    if (at < P.transient) {
      seg = std::min(seg, P.transient - at);
    } else {
      end_of_batch = P.samples * (batch + 1) / B;  // batch b holds samples [N·b/B, N·(b+1)/B)
      seg = std::min(seg, end_of_batch - (at - P.transient));
      rec_batch = static_cast<long>(batch);
    }
    if (!fn(off, seg, rec_batch)) return false;
    off += seg;
    if (rec_batch >= 0 && at + seg - P.transient == end_of_batch) {
      flush(batch);
      ++batch;
    }
  }
  return true;
}

RmsResult run_scalar_fused(const Model& model, const double* cache, const SimPlan& P, const SimOptions& o) {
  const int n = model.n_states(), ny = model.n_outputs();
  const auto kernel = model->simulate_road;
  std::vector<double> z(static_cast<size_t>(n) + 1, 0.0), noise(kFusedBlock);
  z[static_cast<size_t>(n)] = P.q0;
  std::vector<double> sy(static_cast<size_t>(ny), 0.0), sy2(static_cast<size_t>(ny), 0.0);
  std::vector<double> bsum(static_cast<size_t>(ny) * static_cast<size_t>(P.batches), 0.0);
  NormalSource src(o.seed);
  const std::uint64_t total = P.transient + P.samples;
  std::uint64_t batch = 0;
  std::string msg;
  for (std::uint64_t i = 0; i < total; i += kFusedBlock) {
    const std::uint64_t len = std::min<std::uint64_t>(kFusedBlock, total - i);
    src.fill(noise.data(), static_cast<size_t>(len), P.wscale);
    const bool ok = for_segments(
        P, i, len, batch,
        [&](std::uint64_t off, std::uint64_t seg, long rec) {
          const size_t done = kernel(cache, z.data(), noise.data() + off, static_cast<size_t>(seg), P.h, P.a, P.g,
                                     o.blowup, rec >= 0 ? sy.data() : nullptr, rec >= 0 ? sy2.data() : nullptr);
          if (done == seg) return true;
          int j = 0;
          while (j < n && std::fabs(z[static_cast<size_t>(j)]) <= o.blowup) ++j;
          msg = divergence_message(model, j, z[static_cast<size_t>(j)], static_cast<double>(i + off + done + 1) * P.h,
                                   static_cast<double>(P.transient) * P.h);
          return false;
        },
        [&](std::uint64_t b) {
          for (int oi = 0; oi < ny; ++oi) {
            bsum[static_cast<size_t>(oi) * static_cast<size_t>(P.batches) + b] += sy2[static_cast<size_t>(oi)];
            sy[static_cast<size_t>(oi)] = sy2[static_cast<size_t>(oi)] = 0.0;
          }
        });
    if (!ok) return failure(RmsMethod::Simulation, Status::Diverged, msg);
  }
  return finish_scalar(model, P, bsum);
}

/// `cnt` members on one road through the batched kernel; same contract as run_batch.
void run_batch_fused(const Model& model, const double* cache, std::size_t cnt, const SimPlan& P, double blowup,
                     std::uint64_t seed, std::vector<double>& bsum, std::vector<std::string>& message,
                     std::vector<char>& alive_out) {
  const int n = model.n_states(), ny = model.n_outputs();
  const auto kernel = model->simulate_road_batch;
  const size_t nc = static_cast<size_t>(n) * cnt, yc = static_cast<size_t>(ny) * cnt;
  std::vector<double> x(nc, 0.0), sy(yc, 0.0), sy2(yc, 0.0), noise(kFusedBlock);
  std::vector<unsigned char> alive(cnt, 1), alive_before(cnt);
  std::vector<size_t> fail(cnt, 0);
  double q = P.q0;
  NormalSource src(seed);
  const std::uint64_t total = P.transient + P.samples;
  const size_t B = static_cast<size_t>(P.batches);
  std::uint64_t batch = 0;
  for (std::uint64_t i = 0; i < total; i += kFusedBlock) {
    const std::uint64_t len = std::min<std::uint64_t>(kFusedBlock, total - i);
    src.fill(noise.data(), static_cast<size_t>(len), P.wscale);
    const bool ok = for_segments(
        P, i, len, batch,
        [&](std::uint64_t off, std::uint64_t seg, long rec) {
          // The kernel sets members that leave the bounds aside itself (alive, fail_step).
          std::copy(alive.begin(), alive.end(), alive_before.begin());
          const std::uint64_t r = kernel(cnt, cache, x.data(), &q, noise.data() + off, static_cast<size_t>(seg), P.h, P.a,
                                         P.g, blowup, alive.data(), fail.data(), rec >= 0 ? sy.data() : nullptr,
                                         rec >= 0 ? sy2.data() : nullptr);
          const double tr = static_cast<double>(P.transient) * P.h;
          for (size_t m = 0; m < cnt; ++m) {
            if (!alive_before[m] || alive[m]) continue;
            int j = 0;
            while (j < n && std::fabs(x[static_cast<size_t>(j) * cnt + m]) <= blowup) ++j;
            const double t = static_cast<double>(i + off + fail[m] + 1) * P.h;
            message[m] = divergence_message(model, j, x[static_cast<size_t>(std::min(j, n - 1)) * cnt + m], t, tr);
          }
          if (r == seg) return true;
          // The road itself left the bounds: cannot happen for a validated road; as in run_batch.
          const double t = static_cast<double>(i + off + r + 1) * P.h;
          for (size_t m = 0; m < cnt; ++m)
            if (alive[m]) {
              alive[m] = 0;
              message[m] = divergence_message(model, n, q, t, tr);
            }
          return false;
        },
        [&](std::uint64_t b) {
          for (size_t m = 0; m < cnt; ++m)
            for (int oi = 0; oi < ny; ++oi) {
              const size_t k = static_cast<size_t>(oi) * cnt + m;
              if (alive[m]) bsum[(m * static_cast<size_t>(ny) + static_cast<size_t>(oi)) * B + b] += sy2[k];
              sy[k] = sy2[k] = 0.0;
            }
        });
    if (!ok) break;
  }
  for (size_t m = 0; m < cnt; ++m) alive_out[m] = static_cast<char>(alive[m]);
}
}  // namespace

// ------------------------------------------------------------------------------------------------
// Public entry points
// ------------------------------------------------------------------------------------------------

RmsResult rms_covariance(const Model& model, const std::vector<double>& p, const RoadSpec& road) {
  check_sizes(model, p);
  road.validate();
  RmsResult out;
  if (!road_order_supported(model, RmsMethod::Covariance, out)) return out;
  Scratch& s = scratch();
  s.cache.resize(static_cast<size_t>(std::max(model->n_cache, 1)));
  if (!prepare_into(model, p.data(), s.cache.data(), RmsMethod::Covariance, out)) return out;
  const double* cache = s.cache.data();
  return with_linear_algebra(model, [&](auto la) { return decltype(la)::covariance(model, p.data(), cache, road); });
}

RmsGradient rms_covariance_gradient(const Model& model, const std::vector<double>& p, const RoadSpec& road,
                                    const std::vector<int>& wrt) {
  check_sizes(model, p);
  road.validate();
  std::vector<int> all;
  if (wrt.empty()) {
    for (int k = 0; k < model.n_params(); ++k) all.push_back(k);
  } else {
    for (int k : wrt)
      if (k < 0 || k >= model.n_params())
        throw std::invalid_argument("rms_covariance_gradient: parameter index " + std::to_string(k) +
                                    " out of range for model '" + model.name() + "'");
  }
  const std::vector<int>& ks = wrt.empty() ? all : wrt;
  RmsGradient out;
  if (!road_order_supported(model, RmsMethod::Covariance, out.value)) return out;
  if (model->linear_p == nullptr) {
    out.value = failure(RmsMethod::Covariance, Status::Unsupported,
                        "model '" + model.name() +
                            "' does not provide linear_p (the parameter derivatives of its linearisation); "
                            "use finite differences of rms_covariance");
    return out;
  }
  Scratch& s = scratch();
  s.cache.resize(static_cast<size_t>(std::max(model->n_cache, 1)));
  if (!prepare_into(model, p.data(), s.cache.data(), RmsMethod::Covariance, out.value)) return out;
  const double* cache = s.cache.data();
  return with_linear_algebra(
      model, [&](auto la) { return decltype(la)::covariance_gradient(model, p.data(), cache, road, ks); });
}

RmsResult rms_equivalent_linearization(const Model& model, const std::vector<double>& p, const RoadSpec& road,
                                       const EqlOptions& options) {
  check_sizes(model, p);
  road.validate();
  if (options.max_iterations < 1) throw std::invalid_argument("equivalent linearisation: max_iterations must be >= 1");
  const RmsMethod method = RmsMethod::EquivalentLinearization;
  RmsResult out;
  if (!road_order_supported(model, method, out)) return out;
  std::vector<double> cache(static_cast<size_t>(std::max(model->n_cache, 1)));
  if (!prepare_into(model, p.data(), cache.data(), method, out)) return out;
  return with_linear_algebra(
      model, [&](auto la) { return decltype(la)::equivalent(model, p.data(), cache.data(), road, options); });
}

RmsResult rms_simulation(const Model& model, const std::vector<double>& p, const RoadSpec& road,
                         const SimOptions& options) {
  check_sizes(model, p);
  road.validate();
  RmsResult out;
  if (!road_order_supported(model, RmsMethod::Simulation, out)) return out;
  SimPlan plan;
  if (!plan_simulation(model, road, options, plan, out)) return out;
  std::vector<double> cache(static_cast<size_t>(std::max(model->n_cache, 1)));
  if (!prepare_into(model, p.data(), cache.data(), RmsMethod::Simulation, out)) return out;
  if (model->simulate_road != nullptr) return run_scalar_fused(model, cache.data(), plan, options);
  return run_scalar_dispatch(model, cache.data(), plan, options, nullptr);
}

RmsResult rms(const Model& model, const std::vector<double>& p, const RoadSpec& road, RmsMethod method,
              const SimOptions& sim, const EqlOptions& eql) {
  switch (method) {
    case RmsMethod::Covariance: return rms_covariance(model, p, road);
    case RmsMethod::Simulation: return rms_simulation(model, p, road, sim);
    case RmsMethod::EquivalentLinearization: return rms_equivalent_linearization(model, p, road, eql);
  }
  throw std::invalid_argument("rms: unknown method");
}

std::vector<RmsResult> rms_simulation_batch(const Model& model, const std::vector<std::vector<double>>& ps,
                                            const RoadSpec& road, const SimOptions& options) {
  for (const auto& p : ps) check_sizes(model, p);
  road.validate();
  std::vector<RmsResult> results(ps.size());
  RmsResult out;
  if (!road_order_supported(model, RmsMethod::Simulation, out)) {
    std::fill(results.begin(), results.end(), out);
    return results;
  }
  SimPlan plan;
  if (!plan_simulation(model, road, options, plan, out)) {
    std::fill(results.begin(), results.end(), out);
    return results;
  }
  const int n = model.n_states(), ny = model.n_outputs(), nk = std::max(model->n_cache, 1);
  // Admissible members, in order; the others are answered at once.
  std::vector<size_t> members;
  std::vector<double> one(static_cast<size_t>(nk));
  for (size_t i = 0; i < ps.size(); ++i)
    if (prepare_into(model, ps[i].data(), one.data(), RmsMethod::Simulation, results[i])) members.push_back(i);
  const double tq = student_t_quantile(0.975, plan.batches - 1);
  for (size_t c0 = 0; c0 < members.size(); c0 += kChunk) {
    const size_t cnt = std::min(kChunk, members.size() - c0);
    std::vector<double> cache(static_cast<size_t>(nk) * cnt);
    for (size_t m = 0; m < cnt; ++m) {
      (void)model->prepare(ps[members[c0 + m]].data(), one.data());
      for (int k = 0; k < nk; ++k) cache[static_cast<size_t>(k) * cnt + m] = one[static_cast<size_t>(k)];
    }
    std::vector<double> bsum(cnt * static_cast<size_t>(ny) * static_cast<size_t>(plan.batches), 0.0);
    std::vector<std::string> msg(cnt);
    std::vector<char> alive(cnt, 1);
    if (model->simulate_road_batch != nullptr) {
      run_batch_fused(model, cache.data(), cnt, plan, options.blowup, options.seed, bsum, msg, alive);
    } else {
      switch (n) {
        case 4: run_batch<4>(model, cache.data(), cnt, plan, options.blowup, options.seed, bsum, msg, alive); break;
        case 5: run_batch<5>(model, cache.data(), cnt, plan, options.blowup, options.seed, bsum, msg, alive); break;
        default: run_batch<0>(model, cache.data(), cnt, plan, options.blowup, options.seed, bsum, msg, alive); break;
      }
    }
    for (size_t m = 0; m < cnt; ++m) {
      RmsResult& r = results[members[c0 + m]];
      r.method = RmsMethod::Simulation;
      if (!alive[m]) {
        r.status = Status::Diverged;
        r.message = msg[m];
        continue;
      }
      r.rms.resize(static_cast<size_t>(ny));
      r.ci95.resize(static_cast<size_t>(ny));
      for (int o = 0; o < ny; ++o)
        finish_rms(bsum.data() + (m * static_cast<size_t>(ny) + static_cast<size_t>(o)) * static_cast<size_t>(plan.batches),
                   plan.samples, plan.batches, tq, r.rms[static_cast<size_t>(o)], r.ci95[static_cast<size_t>(o)]);
      mark_white_outputs(model, nullptr, r);
    }
  }
  return results;
}

TimeHistory simulate(const Model& model, const std::vector<double>& p, const RoadSpec& road,
                     const SimOptions& options, int decimate) {
  if (decimate < 1) throw std::invalid_argument("simulate: decimate must be >= 1");
  check_sizes(model, p);
  road.validate();
  TimeHistory th;
  if (!road_order_supported(model, RmsMethod::Simulation, th.rms)) return th;
  SimPlan plan;
  if (!plan_simulation(model, road, options, plan, th.rms)) return th;
  std::vector<double> cache(static_cast<size_t>(std::max(model->n_cache, 1)));
  if (!prepare_into(model, p.data(), cache.data(), RmsMethod::Simulation, th.rms)) return th;
  const size_t keep = static_cast<size_t>((plan.samples + static_cast<std::uint64_t>(decimate) - 1) /
                                          static_cast<std::uint64_t>(decimate));
  th.t.reserve(keep);
  th.q.reserve(keep);
  th.y.assign(static_cast<size_t>(model.n_outputs()), {});
  for (auto& v : th.y) v.reserve(keep);
  Recorder rec{decimate, &th};
  th.rms = run_scalar_dispatch(model, cache.data(), plan, options, &rec);
  return th;
}

}  // namespace isd::sim
