// Optimisation over an admittance class (isd/search/admittance_class.h).
#include "isd/search/admittance_class.h"

#include "isd/search/linear_model.h"
#include "isd/synth/compose.h"
#include "isd/synth/derive_linear.h"
#include "isd/realise/positive_real.h"
#include "isd/realise/synthesis.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace isd::search {
namespace {

using Kind = realise::Structure::Kind;

std::string coefficient_name(bool numerator, int power) { return (numerator ? "n" : "d") + std::to_string(power); }

std::string polynomial_text(const std::vector<int>& powers, bool numerator, int normalised, bool logs) {
  std::string out;
  for (auto it = powers.rbegin(); it != powers.rend(); ++it) {
    const int j = *it;
    std::string term;
    if (!numerator && j == normalised)
      term = j == 0 ? "1" : j == 1 ? "s" : "s^" + std::to_string(j);
    else {
      const std::string c = logs ? "10^lg_" + coefficient_name(numerator, j) : coefficient_name(numerator, j);
      term = j == 0 ? c : c + (j == 1 ? "*s" : "*s^" + std::to_string(j));
    }
    out += (out.empty() ? "" : "+") + term;
  }
  return out;
}

// The coefficient range of a face's coefficient (docs/search.md): a numerator coefficient n_j of
// s^j over the normalised s^l has the unit of a spring (j − l = −1), a damper (0), an inerter (1) or
// an inerter times a time^(j−l−1); a denominator coefficient that of a time^(j−l). The element
// kinds' ranges, a decade wider each way (a coefficient is a product or ratio of element values).
void coefficient_range(bool numerator, int j, int l, const ClassOptions& o, double& lo, double& hi) {
  const int m = j - l;
  if (numerator) {
    const int kind = m <= -1  ? static_cast<int>(Kind::Spring)
                     : m == 0 ? static_cast<int>(Kind::Damper)
                              : static_cast<int>(Kind::Inerter);
    lo = o.bounds.lo[kind], hi = o.bounds.hi[kind];
    if (m >= 2) lo *= std::pow(o.time_lo_s, m - 1), hi *= std::pow(o.time_hi_s, m - 1);
  } else {
    lo = std::pow(o.time_lo_s, m), hi = std::pow(o.time_hi_s, m);
  }
  lo /= 10, hi *= 10;
}

// Where each face coefficient lives in a model's parameter vector.
struct FaceIndex {
  ClassFace face;
  std::vector<int> num_index, den_index;  // -1: the normalised coefficient (1)

  void coefficients(const double* p, std::vector<double>& n, std::vector<double>& d) const {
    n.assign(4, 0.0), d.assign(4, 0.0);
    for (size_t i = 0; i < face.numerator.size(); ++i) n[face.numerator[i]] = std::pow(10.0, p[num_index[i]]);
    for (size_t i = 0; i < face.denominator.size(); ++i)
      d[face.denominator[i]] = den_index[i] < 0 ? 1.0 : std::pow(10.0, p[den_index[i]]);
  }
};

// An exact rational with 12 significant digits of v (> 0).
GiNaC::numeric rational12(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.11e", v);
  const std::string t = buf;
  const size_t e = t.find('e');
  std::string digits = t.substr(0, e);
  digits.erase(std::remove(digits.begin(), digits.end(), '.'), digits.end());
  const int exponent = std::stoi(t.substr(e + 1)) - 11;
  const GiNaC::numeric r(digits.c_str());
  const GiNaC::numeric ten(10);
  return exponent >= 0 ? r * ten.power(exponent) : r / ten.power(-exponent);
}

GiNaC::ex polynomial(const std::vector<GiNaC::numeric>& c, const GiNaC::symbol& s) {
  GiNaC::ex p = 0;
  for (size_t j = 0; j < c.size(); ++j) p += c[j] * GiNaC::pow(s, static_cast<int>(j));
  return p;
}

struct FaceOutcome {
  bool have = false;
  optim::OptimizeResult r;
  FaceIndex index;
  std::vector<double> params;  // the model's full parameter vector at the best design
};

FaceOutcome optimise_face(const synth::Network& host, const std::string& slot, const ClassFace& face,
                          const ClassOptions& o) {
  FaceOutcome out;
  std::vector<double> mid, lo, hi;
  const int l = face.normalised();
  for (int j : face.numerator) {
    double a, b;
    coefficient_range(true, j, l, o, a, b);
    lo.push_back(std::log10(a)), hi.push_back(std::log10(b)), mid.push_back(0.5 * (lo.back() + hi.back()));
  }
  for (int j : face.denominator) {
    if (j == l) continue;
    double a, b;
    coefficient_range(false, j, l, o, a, b);
    lo.push_back(std::log10(a)), hi.push_back(std::log10(b)), mid.push_back(0.5 * (lo.back() + hi.back()));
  }
  synth::DerivedModel derived;
  try {
    synth::Network net = host;
    synth::fill_slot(net, slot, synth::parse_network(face_network_text(face, mid, lo, hi), "<class face>"));
    derived = synth::derive_linear(net);
  } catch (const synth::Error&) {
    return out;  // a face the host cannot take (e.g. a singular mass matrix): no design
  }
  FaceIndex idx;
  idx.face = face;
  auto param_position = [&](const std::string& name) {
    for (size_t i = 0; i < derived.param_names.size(); ++i)
      if (derived.param_names[i] == slot + "." + name) return static_cast<int>(i) + 1;  // registry number at 0
    throw std::logic_error("optimize_class: face parameter " + name + " missing");
  };
  for (int j : face.numerator) idx.num_index.push_back(param_position("lg_" + coefficient_name(true, j)));
  for (int j : face.denominator)
    idx.den_index.push_back(j == l ? -1 : param_position("lg_" + coefficient_name(false, j)));
  ExtraCondition pr;
  pr.reason = "the slot's admittance is not positive real";
  pr.admissible = [idx](const double* p) {
    std::vector<double> n, d;
    idx.coefficients(p, n, d);
    return positive_real_numeric(n, d);
  };
  const Model model = numeric_linear_model(derived, pr);

  optim::DesignProblem pb;
  pb.model = model;
  pb.base_params = model.defaults();
  for (int j : face.numerator)
    pb.variables.push_back(optim::make_variable(model, slot + ".lg_" + coefficient_name(true, j),
                                                lo[pb.variables.size()], hi[pb.variables.size()]));
  for (int j : face.denominator)
    if (j != l)
      pb.variables.push_back(optim::make_variable(model, slot + ".lg_" + coefficient_name(false, j),
                                                  lo[pb.variables.size()], hi[pb.variables.size()]));
  pb.road = o.road;
  pb.method = sim::RmsMethod::Covariance;
  if (o.problem) o.problem(model, pb);

  for (unsigned run = 0; run < std::max(1u, o.starts); ++run) {
    optim::GaOptions ga = o.ga;
    ga.progress = nullptr;
    ga.seed = o.ga.seed + run;
    try {
      optim::OptimizeResult one = optim::optimize_paper_ga(pb, ga);
      if (o.refine) {
        // The multi-start refinement of `isd optimize` and of the structure search (enumerate.cpp),
        // so that a face's optimum is compared with the layouts' on equal terms.
        optim::MultiStartOptions ms;
        ms.refine = o.refine_options;
        optim::refine_multistart(pb, one, ms);
      }
      if (!out.have || (one.feasible && !out.r.feasible) || (one.feasible == out.r.feasible && one.J < out.r.J)) {
        const std::uint64_t evaluations = out.r.evaluations + one.evaluations;
        out.r = std::move(one);
        out.r.evaluations = evaluations;
        out.have = true;
      }
    } catch (const optim::NoAdmissibleDesign&) {
      // no admissible design from this start
    }
  }
  out.index = idx;
  if (out.have) {
    out.params = pb.base_params;
    for (size_t i = 0; i < pb.variables.size() && i < out.r.best_x.size(); ++i)
      out.params[static_cast<size_t>(pb.variables[i].index)] = out.r.best_x[i];
  }
  return out;
}

}  // namespace

std::optional<AdmittanceClass> admittance_class_from_name(const std::string& name) {
  if (name == "biquadratic") return AdmittanceClass::Biquadratic;
  if (name == "bicubic") return AdmittanceClass::Bicubic;
  return std::nullopt;
}

std::string to_string(AdmittanceClass c) { return c == AdmittanceClass::Biquadratic ? "biquadratic" : "bicubic"; }

int class_degree(AdmittanceClass c) { return c == AdmittanceClass::Biquadratic ? 2 : 3; }

std::string ClassFace::text() const {
  return "(" + polynomial_text(numerator, true, normalised(), false) + ")/(" +
         polynomial_text(denominator, false, normalised(), false) + ")";
}

std::vector<ClassFace> class_faces(AdmittanceClass c) {
  const int n = class_degree(c) + 1;
  auto powers = [](int mask) {
    std::vector<int> p;
    for (int j = 0; j < 4; ++j)
      if (mask & (1 << j)) p.push_back(j);
    return p;
  };
  std::vector<ClassFace> faces;
  for (int nm = 1; nm < (1 << n); ++nm)
    for (int dm = 1; dm < (1 << n); ++dm) {
      ClassFace f{powers(nm), powers(dm)};
      const int low_n = f.numerator.front(), low_d = f.denominator.front();
      const int deg_n = f.numerator.back(), deg_d = f.denominator.back();
      if (std::abs(deg_n - deg_d) > 1 || std::abs(low_n - low_d) > 1 || std::min(low_n, low_d) > 0) continue;
      faces.push_back(f);
    }
  std::stable_sort(faces.begin(), faces.end(), [](const ClassFace& a, const ClassFace& b) {
    return a.free_coefficients() < b.free_coefficients();
  });
  return faces;
}

bool positive_real_numeric(const std::vector<double>& nv, const std::vector<double>& dv, double* min_real_part) {
  double N[4] = {0, 0, 0, 0}, D[4] = {0, 0, 0, 0};
  for (size_t j = 0; j < nv.size() && j < 4; ++j) N[j] = nv[j];
  for (size_t j = 0; j < dv.size() && j < 4; ++j) D[j] = dv[j];
  if (min_real_part) *min_real_part = NAN;
  for (int j = 0; j < 4; ++j)
    if (N[j] < 0 || D[j] < 0 || !std::isfinite(N[j]) || !std::isfinite(D[j])) return false;
  // (2) A(x) = Re N(jω)·D(−jω) = (N0 − N2 x)(D0 − D2 x) + x (N1 − N3 x)(D1 − D3 x) ≥ 0 on x ≥ 0.
  const double a[4] = {N[0] * D[0], N[1] * D[1] - N[0] * D[2] - N[2] * D[0], N[2] * D[2] - N[1] * D[3] - N[3] * D[1],
                       N[3] * D[3]};
  auto A = [&](double x) { return ((a[3] * x + a[2]) * x + a[1]) * x + a[0]; };
  // Rounding scale of A at x: the sum of the magnitudes of its terms.
  auto scale = [&](double x) {
    double s = 0, xp = 1;
    for (int j = 0; j < 4; ++j, xp *= x) s += std::fabs(a[j]) * xp;
    return s;
  };
  double lowest = A(0.0), worst = lowest / std::max(scale(0.0), 1e-300);
  int top = 3;
  while (top > 0 && a[top] == 0.0) --top;
  if (a[top] < 0 && top > 0) {
    if (min_real_part) *min_real_part = -INFINITY;
    return false;
  }
  // The critical points: roots of A′(x) = a1 + 2 a2 x + 3 a3 x².
  std::vector<double> crit;
  const double qa = 3 * a[3], qb = 2 * a[2], qc = a[1];
  if (qa != 0) {
    const double disc = qb * qb - 4 * qa * qc;
    if (disc >= 0) {
      const double r = std::sqrt(disc);
      // The stable form of the two roots.
      const double q = -0.5 * (qb + (qb >= 0 ? r : -r));
      if (q != 0) crit.push_back(qc / q);
      crit.push_back(q / qa);
    }
  } else if (qb != 0) {
    crit.push_back(-qc / qb);
  }
  for (double x : crit)
    if (x > 0 && std::isfinite(x)) {
      const double v = A(x);
      lowest = std::min(lowest, v);
      worst = std::min(worst, v / std::max(scale(x), 1e-300));
    }
  if (min_real_part) *min_real_part = lowest;
  if (worst < -1e-12) return false;
  // (1) N + D strictly Hurwitz: every coefficient up to its degree positive, and for degree 3 the
  // Routh condition P2·P1 > P3·P0.
  double P[4];
  int deg = -1;
  for (int j = 0; j < 4; ++j) {
    P[j] = N[j] + D[j];
    if (P[j] > 0) deg = j;
  }
  if (deg < 0) return false;
  for (int j = 0; j <= deg; ++j)
    if (!(P[j] > 0)) return false;
  if (deg == 3 && !(P[2] * P[1] > P[3] * P[0])) return false;
  return true;
}

std::string face_network_text(const ClassFace& face, const std::vector<double>& v, const std::vector<double>& lo,
                              const std::vector<double>& hi) {
  std::ostringstream o;
  o.precision(17);
  o << "# A face of an admittance class: coefficients as log10 parameters, the lowest denominator one 1\n";
  o << "network class_face\nport a b\n";
  size_t i = 0;
  auto param = [&](bool numerator, int j) {
    o << "param lg_" << coefficient_name(numerator, j) << " = " << v.at(i) << " [" << lo.at(i) << ", " << hi.at(i)
      << "]\n";
    ++i;
  };
  for (int j : face.numerator) param(true, j);
  for (int j : face.denominator)
    if (j != face.normalised()) param(false, j);
  o << "admittance y a b Y = (" << polynomial_text(face.numerator, true, face.normalised(), true) << ")/("
    << polynomial_text(face.denominator, false, face.normalised(), true) << ")\n";
  return o.str();
}

ClassResult optimize_class(const synth::Network& host, const std::string& slot, AdmittanceClass cls,
                           const ClassOptions& o) {
  bool found_slot = false;
  for (const synth::Slot& s : host.slots) found_slot = found_slot || s.name == slot;
  if (!found_slot) throw std::invalid_argument("network '" + host.name + "' has no slot '" + slot + "'");
  const std::vector<ClassFace> faces = class_faces(cls);
  ClassResult out;
  out.cls = cls;
  out.faces = faces.size();
  FaceOutcome best;
  for (size_t i = 0; i < faces.size(); ++i) {
    FaceOutcome f = optimise_face(host, slot, faces[i], o);
    if (f.have && f.r.feasible) ++out.faces_feasible;
    // Feasible before infeasible, then J; the simpler face (earlier) on a tie.
    if (f.have &&
        (!best.have || (f.r.feasible && !best.r.feasible) || (f.r.feasible == best.r.feasible && f.r.J < best.r.J)))
      best = std::move(f);
    if (o.progress) o.progress(i + 1, faces.size());
  }
  if (!best.have) throw std::runtime_error("no face of the " + to_string(cls) + " class has an admissible design");
  out.face = best.index.face;
  out.result = best.r;
  best.index.coefficients(best.params.data(), out.numerator, out.denominator);
  const int degree = class_degree(cls);
  out.numerator.resize(static_cast<size_t>(degree) + 1), out.denominator.resize(static_cast<size_t>(degree) + 1);
  // The coefficients as the user reads them (the optimiser's variables are their log10).
  out.result.best.clear();
  for (int j : out.face.numerator) out.result.best[slot + "." + coefficient_name(true, j)] = out.numerator[j];
  for (int j : out.face.denominator) out.result.best[slot + "." + coefficient_name(false, j)] = out.denominator[j];

  // The exact Y: 12 significant digits, then the smallest relative shift N += δ·D (a parallel
  // damper δ·scale) that makes it exactly positive real, when rounding left it just outside.
  const GiNaC::symbol& s = out.laplace;
  std::vector<GiNaC::numeric> n, d;
  double n_max = 0, d_max = 0;
  for (double v : out.numerator) n.push_back(v > 0 ? rational12(v) : GiNaC::numeric(0)), n_max = std::max(n_max, v);
  for (double v : out.denominator) d.push_back(v > 0 ? rational12(v) : GiNaC::numeric(0)), d_max = std::max(d_max, v);
  const GiNaC::ex N = polynomial(n, s), D = polynomial(d, s);
  GiNaC::ex y = (N / D).normal();
  if (realise::check_positive_real(y, s).positive_real) {
    out.note = "the optimum's coefficients rounded to 12 significant digits";
  } else {
    bool ok = false;
    for (int e = -12; e <= -4 && !ok; ++e) {
      const GiNaC::numeric delta = rational12(std::pow(10.0, e) * n_max / d_max);
      const GiNaC::ex shifted = ((N + delta * D) / D).normal();
      if (realise::check_positive_real(shifted, s).positive_real) {
        y = shifted, ok = true;
        out.note =
            "the optimum lies on the positive-real boundary: its coefficients rounded to 12 significant "
            "digits, plus a parallel damper of " +
            realise::value_text(delta) + " N*s/m (1e" + std::to_string(e) +
            " relative) to make Y exactly positive real";
      }
    }
    if (!ok) throw std::runtime_error("the optimum's admittance is not exactly positive real after rounding");
  }
  out.admittance = y;
  out.admittance_text = realise::rational_string(y, s);
  return out;
}

}  // namespace isd::search
