// realise_by_structure(): the simplest series–parallel realisation of Y found by enumerating
// structures and fitting their element values (isd/realise/series_parallel.h, docs/synthesis.md).
#include "isd/realise/series_parallel.h"

#include "family.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>

namespace isd::realise {
namespace {

using GiNaC::ex;
using GiNaC::numeric;
using Kind = Structure::Kind;

/// The structure's admittance at the given element values (depth-first order), in lowest terms.
ex admittance_at(const Structure& st, const std::vector<ex>& values, const GiNaC::symbol& s) {
  size_t next = 0;
  std::function<ex(const Structure&)> y = [&](const Structure& t) -> ex {
    switch (t.kind) {
      case Kind::Spring:
        return values[next++] / s;
      case Kind::Damper:
        return values[next++];
      case Kind::Inerter:
        return values[next++] * s;
      case Kind::Parallel: {
        ex sum = 0;
        for (const Structure& p : t.parts) sum += y(p);
        return sum;
      }
      case Kind::Series: {
        ex compliance = 0;
        for (const Structure& p : t.parts) compliance += 1 / y(p);
        return 1 / compliance;
      }
    }
    return 0;
  };
  return y(st).normal();
}

std::string signature_of(const ex& y, const GiNaC::symbol& s) {
  const ex nd = y.numer_denom();
  return family_fit::support_signature(nd.op(0).expand(), nd.op(1).expand(), s);
}

/// The first continued-fraction convergent of v with a denominator up to 10⁶ that is within 1e-9
/// relative of v (a candidate only: the caller checks the realisation symbolically).
std::optional<numeric> small_rational(double v) {
  if (!(v > 0) || !std::isfinite(v)) return std::nullopt;
  long long p0 = 0, q0 = 1, p1 = 1, q1 = 0;
  double x = v;
  for (int i = 0; i < 40; ++i) {
    const double a = std::floor(x);
    if (a > 1e12) break;
    const long long ai = static_cast<long long>(a);
    const long long p2 = ai * p1 + p0, q2 = ai * q1 + q0;
    if (q2 > 1000000) break;
    p0 = p1, q0 = q1, p1 = p2, q1 = q2;
    if (std::abs(double(p1) / double(q1) - v) <= 1e-9 * v) return numeric(p1) / numeric(q1);
    const double frac = x - a;
    if (frac < 1e-15) break;
    x = 1 / frac;
  }
  return std::nullopt;
}

/// The realisation's elements: a parallel composition places its parts between the same nodes, a
/// series one chains them through new internal nodes n1, n2, …
Realisation build(const Structure& st, const std::vector<ex>& values) {
  Realisation r;
  r.method = "series-parallel";
  const std::vector<StructureElement> names = structure_elements(st);
  size_t next = 0;
  int nodes = 0;
  std::function<void(const Structure&, const std::string&, const std::string&)> place =
      [&](const Structure& t, const std::string& a, const std::string& b) {
        if (t.kind == Kind::Parallel) {
          for (const Structure& p : t.parts) place(p, a, b);
        } else if (t.kind == Kind::Series) {
          std::string from = a;
          for (size_t i = 0; i < t.parts.size(); ++i) {
            const std::string to = i + 1 == t.parts.size() ? b : "n" + std::to_string(++nodes);
            place(t.parts[i], from, to);
            from = to;
          }
        } else {
          const char* kind = t.kind == Kind::Spring ? "spring" : t.kind == Kind::Damper ? "damper" : "inerter";
          r.elements.push_back({kind, names[next].name, values[next], a, b, "", ""});
          ++next;
        }
      };
  place(st, r.port_a, r.port_b);
  return r;
}

struct Target {
  std::string signature;
  std::vector<double> coeff;  ///< normalised, in family_of's order (the support, numerator first)
};

Target target_of(const ex& y, const GiNaC::symbol& s) {
  const ex nd = y.normal().numer_denom();
  const ex num = nd.op(0).expand(), den = nd.op(1).expand();
  for (const ex& p : {num, den})
    for (int k = 0; k <= p.degree(s); ++k)
      if (!GiNaC::is_a<numeric>(p.coeff(s, k)))
        throw std::invalid_argument(
            "realise_by_structure: Y is not a rational function of s with numeric coefficients");
  Target t;
  t.signature = family_fit::support_signature(num, den, s);
  const ex lead = den.coeff(s, den.degree(s));
  for (const ex& p : {num, den})
    for (int k = 0; k <= p.degree(s); ++k) {
      const ex c = p.coeff(s, k);
      if (!c.is_zero()) t.coeff.push_back(GiNaC::ex_to<numeric>((c / lead).evalf()).to_double());
    }
  return t;
}

/// The structure's values fitted to Y, exact or floating, or nothing.
std::optional<StructureRealisation> try_structure(const Structure& st, const Target& target, const ex& y,
                                                  const GiNaC::symbol& s, const RealiseOptions& o,
                                                  std::mt19937_64& rng) {
  const family_fit::Family f = family_fit::family_of(st);
  if (f.signature != target.signature) return std::nullopt;  // the generic test said so; be safe
  std::vector<double> logp;
  const double tol = o.tolerance;
  const double cost = family_fit::fit_family(f, target.coeff, rng, o.starts, logp, 1e-26);
  if (!(cost <= 0.5 * tol * tol)) return std::nullopt;
  std::vector<double> p(logp.size());
  for (size_t i = 0; i < p.size(); ++i) p[i] = std::exp(logp[i]);
  // Exact when every value is a small rational that reproduces Y as a symbolic identity.
  std::vector<ex> exact;
  for (double v : p)
    if (auto q = small_rational(v)) exact.push_back(*q);
  if (exact.size() == p.size()) {
    Realisation r = build(st, exact);
    if (check_realisation(r, y, s).symbolic) {
      r.check = "symbolic";
      return StructureRealisation{st, std::move(r), true, 0};
    }
  }
  std::vector<ex> floating;
  for (double v : p) floating.push_back(numeric(v));
  Realisation r = build(st, floating);
  const std::vector<double> got = f.normalised(logp);
  double worst = 0;
  for (size_t j = 0; j < got.size(); ++j) worst = std::max(worst, std::abs(got[j] / target.coeff[j] - 1));
  const double points = check_realisation(r, y, s).relative_error;
  if (!(worst <= tol) || !(points <= 100 * tol)) return std::nullopt;
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "numeric: floating values (a Ceres fit in log values); Y's normalised coefficients reproduced to "
                "relative %.1e (tolerance %.0e), the nodal analysis to %.1e at 8 points",
                worst, tol, points);
  r.check = buf;
  r.notes.push_back("the element values are floating-point numbers (a numerical fit), not exact");
  r.exact_values = false;
  r.max_relative_error = worst;
  return StructureRealisation{st, std::move(r), false, worst};
}

}  // namespace

RealiseResult realise_by_structure(const ex& y_in, const GiNaC::symbol& s, const RealiseOptions& o) {
  const ex y = y_in.normal();
  const Target target = target_of(y, s);
  RealiseResult out;
  const std::vector<Structure> all = series_parallel_structures(o.budget);
  out.structures = all.size();
  std::mt19937_64 rng(o.seed);
  std::uniform_int_distribution<int> generic(1, 1000000);
  int found_at = -1;  // the element count of the first realisation: only that level is finished
  for (const Structure& st : all) {
    const int n = st.elements();
    if (found_at >= 0 && n > found_at) break;
    // Degrees and support at generic (random integer) values: exact, and cheap (univariate).
    std::vector<ex> values;
    for (int i = 0; i < n; ++i) values.push_back(numeric(generic(rng)));
    if (signature_of(admittance_at(st, values, s), s) != target.signature) continue;
    ++out.candidates;
    auto got = try_structure(st, target, y, s, o, rng);
    if (!got) continue;
    if (!out.found || (got->exact && !out.found->exact)) out.found = std::move(got);
    found_at = n;
    if (out.found->exact) break;
  }
  const std::string counts = std::to_string(out.structures) + " structures, " + std::to_string(out.candidates) +
                             " with Y's degrees and coefficient support, fitted";
  const std::string budget = std::to_string(o.budget.max_elements) + " elements";
  if (!out.found) {
    out.summary = "no series-parallel structure of at most " + budget + " realises Y (" + counts + ")";
  } else {
    out.summary = "structure search: " + structure_text(out.found->structure) + " (" +
                  std::to_string(out.found->structure.elements()) + " elements, " +
                  (out.found->exact ? "exact values" : "floating values") +
                  "), the fewest elements found among the series-parallel structures within " + budget + " (" + counts +
                  ")";
    out.found->realisation.why = out.summary;
    out.found->realisation.structure = structure_text(out.found->structure);
  }
  return out;
}

}  // namespace isd::realise
