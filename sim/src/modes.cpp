// The modes of a linearisation (isd/sim/modes.h): Eigen's real eigensolver, eigenvalue condition
// numbers from the spectral projectors, refusal of modes that the arithmetic cannot resolve.
#include "isd/sim/modes.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace isd::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string number(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

}  // namespace

namespace {

/// The states before the first state of an output's weighting filter (w<k>_<OUTPUT>).
int network_states(const Model& model) {
  const std::vector<std::string> outputs = model.output_names();
  for (int i = 0; i < model.n_states(); ++i) {
    const std::string s = model->state_names[i];
    size_t k = 1;
    while (k < s.size() && std::isdigit(static_cast<unsigned char>(s[k]))) ++k;
    if (s.size() > k + 1 && s[0] == 'w' && k > 1 && s[k] == '_' &&
        std::find(outputs.begin(), outputs.end(), s.substr(k + 1)) != outputs.end())
      return i;
  }
  return model.n_states();
}

}  // namespace

ModesResult modes(const Model& model, const std::vector<double>& p) {
  ModesResult out;
  Prepared prep;
  try {
    prep = prepare(model, p);
  } catch (const InadmissibleError& e) {
    out.status = ModesResult::Status::Inadmissible;
    out.message = e.what();
    return out;
  }
  const int nt = model.n_states(), ny = model.n_outputs(), nu = isd_model_n_inputs(&model.raw());
  if (nt == 0) {
    out.status = ModesResult::Status::NoStates;
    out.message = "the model has no states, hence no modes";
    return out;
  }
  std::vector<double> A(static_cast<size_t>(nt * nt)), B(static_cast<size_t>(nt * nu)), C(static_cast<size_t>(ny * nt)),
      D(static_cast<size_t>(ny * nu));
  model->linear(prep.p.data(), prep.cache.data(), A.data(), B.data(), C.data(), D.data());
  // The states of a weighted output's filter (w1_OUT, w2_OUT, …, after every other state,
  // docs/weightings.md) are no part of the network: nothing of the network reads them, so A is block
  // lower-triangular and the network's modes are those of its leading block.
  const int n = network_states(model);
  if (n == 0) {
    out.status = ModesResult::Status::NoStates;
    out.message = "the network has no states (only its outputs' weighting filters), hence no modes";
    return out;
  }
  Eigen::MatrixXd M(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = A[static_cast<size_t>(i * nt + j)];
  if (!M.allFinite()) {
    out.status = ModesResult::Status::NotTrusted;
    out.message = "the linearisation has non-finite entries at these parameters";
    return out;
  }

  Eigen::EigenSolver<Eigen::MatrixXd> es(M, /*computeEigenvectors=*/true);
  if (es.info() != Eigen::Success) {
    out.status = ModesResult::Status::NotTrusted;
    out.message = "the eigenvalue iteration did not converge";
    return out;
  }
  const Eigen::VectorXcd lambda = es.eigenvalues();
  const Eigen::MatrixXcd V = es.eigenvectors();
  const double norm_a = M.norm();  // Frobenius ≥ spectral: a safe upper bound in the error estimate
  const double eps = std::numeric_limits<double>::epsilon();

  // Left eigenvectors are the rows of V⁻¹. A defective A has a singular V: every eigenvalue of the
  // defective block is then only accurate to about ε^(1/k), and the projector norms below blow up.
  Eigen::PartialPivLU<Eigen::MatrixXcd> lu(V);
  const Eigen::MatrixXcd W = lu.inverse();

  // Eigenvalues that coincide to rounding form one cluster: its spectral projector P = V_G W_G has
  // a norm that measures the cluster's conditioning even when the individual eigenvectors are an
  // arbitrary basis of a repeated (semisimple) eigenspace, as for left/right-symmetric vehicles.
  const double cluster_tol = 1e-8 * std::max(norm_a, 1e-300);
  std::vector<int> cluster(static_cast<size_t>(n), -1);
  int n_clusters = 0;
  for (int i = 0; i < n; ++i) {
    if (cluster[static_cast<size_t>(i)] >= 0) continue;
    cluster[static_cast<size_t>(i)] = n_clusters;
    for (int j = i + 1; j < n; ++j)
      if (cluster[static_cast<size_t>(j)] < 0 && std::abs(lambda(j) - lambda(i)) <= cluster_tol)
        cluster[static_cast<size_t>(j)] = n_clusters;
    ++n_clusters;
  }

  for (int i = 0; i < n; ++i)
    if (std::string(model->state_names[i]).rfind("x_", 0) == 0) out.shape_states.push_back(i);
  if (out.shape_states.empty())
    for (int i = 0; i < n; ++i) out.shape_states.push_back(i);

  for (int i = 0; i < n; ++i) {
    const std::complex<double> l = lambda(i);
    if (l.imag() < 0) continue;  // the conjugate of a pair member already listed
    std::vector<int> members;
    for (int j = 0; j < n; ++j)
      if (cluster[static_cast<size_t>(j)] == cluster[static_cast<size_t>(i)]) members.push_back(j);
    Eigen::MatrixXcd P = Eigen::MatrixXcd::Zero(n, n);
    for (int j : members) P += V.col(j) * W.row(j);
    const double kappa = P.jacobiSvd().singularValues()(0);
    Mode m;
    m.eigenvalue = l;
    m.condition = std::isfinite(kappa) ? kappa : std::numeric_limits<double>::infinity();
    m.error_bound = m.condition * eps * norm_a;
    const double scale = std::max(std::abs(l), norm_a * 1e-12);
    if (!(m.error_bound <= kModeTolerance * scale)) {
      out.status = ModesResult::Status::NotTrusted;
      std::ostringstream why;
      why << "the eigenvalue " << number(l.real()) << (l.imag() >= 0 ? " + " : " - ") << number(std::abs(l.imag()))
          << "j cannot be resolved to " << kModeTolerance << " relative (condition number " << number(m.condition)
          << ": the linearisation is defective or nearly so, e.g. a repeated eigenvalue with one eigenvector)";
      out.message = why.str();
      out.modes.clear();
      return out;
    }
    m.oscillatory = l.imag() > 0;
    m.repeated = members.size() > 1;
    const double wn = std::abs(l);
    if (m.oscillatory) {
      m.frequency_hz = wn / (2 * kPi);
      m.damping_ratio = -l.real() / wn;
    } else {
      m.time_constant_s = l.real() != 0 ? -1.0 / l.real() : std::numeric_limits<double>::infinity();
    }
    // Shape: the largest component over the shape states becomes 1 at phase 0.
    int big = out.shape_states.front();
    for (int k : out.shape_states)
      if (std::abs(V(k, i)) > std::abs(V(big, i))) big = k;
    const std::complex<double> ref = V(big, i);
    for (int k : out.shape_states) m.shape.push_back(k == big ? 1.0 : ref != 0.0 ? V(k, i) / ref : 0.0);
    out.modes.push_back(m);
  }
  std::stable_sort(out.modes.begin(), out.modes.end(), [](const Mode& a, const Mode& b) {
    if (a.oscillatory != b.oscillatory) return a.oscillatory;
    return a.oscillatory ? a.frequency_hz < b.frequency_hz : std::abs(a.eigenvalue) < std::abs(b.eigenvalue);
  });
  return out;
}

std::vector<std::complex<double>> eigenvalues(const std::vector<double>& A, int n) {
  if (n <= 0) return {};
  Eigen::MatrixXd M(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M(i, j) = A[static_cast<size_t>(i * n + j)];
  const Eigen::VectorXcd ev = M.eigenvalues();
  return {ev.data(), ev.data() + ev.size()};
}

std::vector<std::complex<double>> polynomial_roots(std::vector<double> c) {
  while (!c.empty() && c.front() == 0) c.erase(c.begin());
  std::vector<std::complex<double>> out;
  while (c.size() > 1 && c.back() == 0) {
    out.emplace_back(0.0, 0.0);
    c.pop_back();
  }
  const int deg = static_cast<int>(c.size()) - 1;
  if (deg < 1) return out;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(deg, deg);
  for (int j = 0; j < deg; ++j) M(0, j) = -c[static_cast<size_t>(j + 1)] / c[0];
  for (int i = 1; i < deg; ++i) M(i, i - 1) = 1;
  const Eigen::VectorXcd ev = M.eigenvalues();
  out.insert(out.end(), ev.data(), ev.data() + ev.size());
  return out;
}

}  // namespace isd::sim
