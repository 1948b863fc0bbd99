// The structure search of isd/search/enumerate.h.
#include "isd/search/enumerate.h"

#include "isd/search/linear_model.h"
#include "isd/synth/compose.h"
#include "isd/synth/derive_linear.h"
#include "isd/realise/positive_real.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace isd::search {
namespace {

using Kind = realise::Structure::Kind;

// The start values of a candidate's file: the geometric middle of each kind's range (the GA starts
// from a random population anyway; the file's defaults only have to be admissible).
std::vector<double> middle_values(const std::vector<realise::StructureElement>& elements,
                                  const realise::KindBounds& b) {
  std::vector<double> v;
  for (const auto& e : elements) {
    const int k = static_cast<int>(e.kind);
    v.push_back(b.lo[k] > 0 ? std::sqrt(b.lo[k] * b.hi[k]) : 0.5 * (b.lo[k] + b.hi[k]));
  }
  return v;
}

void check_slot(const synth::Network& host, const std::string& slot) {
  for (const synth::Slot& s : host.slots)
    if (s.name == slot) return;
  std::string names;
  for (const synth::Slot& s : host.slots) names += (names.empty() ? "" : ", ") + s.name;
  throw std::invalid_argument("network '" + host.name + "' has no slot '" + slot + "'" +
                              (names.empty() ? std::string(" (it has no slots)") : " (its slots: " + names + ")"));
}

}  // namespace

// Derives, optimises and scores one structure in the slot.
Candidate evaluate_candidate(const synth::Network& host, const std::string& slot, const realise::Structure& s,
                             const EnumerateOptions& o) {
  Candidate c;
  c.structure = s;
  c.text = realise::structure_text(s);
  c.elements = realise::structure_elements(s);
  const GiNaC::symbol laplace("s");
  c.admittance = realise::rational_string(realise::structure_admittance(s, laplace), laplace);
  c.J = NAN;
  const std::vector<double> start = middle_values(c.elements, o.bounds);
  c.network = realise::structure_network_text(s, "candidate", start, o.bounds);

  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  synth::DerivedModel derived;
  try {
    const synth::Network part = synth::parse_network(c.network, "<candidate " + c.text + ">");
    synth::Network net = host;
    synth::fill_slot(net, slot, part);
    derived = synth::derive_linear(net);  // no transfer functions: the covariance needs A, B, C, D only
  } catch (const synth::Error& e) {
    c.reason = std::string("cannot derive the filled network: ") + e.what();
    return c;
  }
  // A nonlinear host makes every candidate nonlinear: numeric_linear_model refuses it (thrown on).
  const Model model = numeric_linear_model(derived);
  const auto t1 = Clock::now();
  c.derive_seconds = std::chrono::duration<double>(t1 - t0).count();

  optim::DesignProblem pb;
  pb.model = model;
  pb.base_params = model.defaults();
  for (const realise::StructureElement& e : c.elements) {
    const int k = static_cast<int>(e.kind);
    pb.variables.push_back(optim::make_variable(model, slot + "." + e.name, o.bounds.lo[k], o.bounds.hi[k]));
  }
  pb.road = o.road;
  pb.method = sim::RmsMethod::Covariance;
  if (o.problem) o.problem(model, pb);

  optim::OptimizeResult r;
  bool have = false;
  for (unsigned run = 0; run < std::max(1u, o.starts); ++run) {
    optim::GaOptions ga = o.ga;
    ga.progress = nullptr;
    ga.seed = o.ga.seed + run;
    try {
      optim::OptimizeResult one = optim::optimize_paper_ga(pb, ga);
      if (o.refine) {
        // The multi-start refinement of `isd optimize` (docs/optimization.md), so that a candidate
        // is scored at its optimum as its hand-written network would be.
        optim::MultiStartOptions ms;
        ms.refine = o.refine_options;
        optim::refine_multistart(pb, one, ms);
      }
      // Feasible before infeasible, then the lower J; the earlier start on a tie (deterministic).
      if (!have || (one.feasible && !r.feasible) || (one.feasible == r.feasible && one.J < r.J)) {
        const std::uint64_t evaluations = r.evaluations + one.evaluations;
        r = std::move(one);
        r.evaluations = evaluations;
        have = true;
      }
    } catch (const optim::NoAdmissibleDesign& e) {
      c.reason = e.what();
    }
  }
  c.optimise_seconds = std::chrono::duration<double>(Clock::now() - t1).count();
  if (!have) return c;
  c.reason.clear();
  c.values = r.best_x;
  c.objective_names = r.objective_names;
  c.objectives = r.objectives;
  c.output_names = r.outputs;
  c.rms = r.rms;
  c.J = r.J;
  c.feasible = r.feasible;
  c.evaluations = r.evaluations;
  if (!r.feasible) c.reason = "the best design found violates a constraint";
  c.network = realise::structure_network_text(s, "candidate", c.values, o.bounds);
  return c;
}

realise::KindBounds default_kind_bounds() {
  realise::KindBounds b;
  b.given = true;
  b.lo[static_cast<int>(Kind::Spring)] = 100, b.hi[static_cast<int>(Kind::Spring)] = 500000;
  b.lo[static_cast<int>(Kind::Damper)] = 100, b.hi[static_cast<int>(Kind::Damper)] = 20000;
  b.lo[static_cast<int>(Kind::Inerter)] = 1, b.hi[static_cast<int>(Kind::Inerter)] = 1000;
  return b;
}

EnumeratePlan plan_enumeration(const synth::Network& host, const std::string& slot, const EnumerateOptions& o) {
  check_slot(host, slot);
  for (int k = 0; k < 3; ++k)
    if (!(o.bounds.lo[k] > 0) || !(o.bounds.hi[k] > o.bounds.lo[k]) || !std::isfinite(o.bounds.hi[k]))
      throw std::invalid_argument("element bounds must satisfy 0 < LO < HI < infinity");
  EnumeratePlan plan;
  const std::vector<realise::Structure> all = realise::series_parallel_structures(o.budget);
  plan.structures = all.size();
  if (all.empty()) throw std::invalid_argument("no series-parallel structure fits the budget");
  plan.kept = realise::distinct_by_admittance(all, o.dedup_seed).kept;
  return plan;
}

void rank_candidates(std::vector<Candidate>& candidates) {
  // Stable: equal J keeps the canonical (simplest first) order.
  std::stable_sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    if (a.feasible != b.feasible) return a.feasible;
    const bool an = std::isnan(a.J), bn = std::isnan(b.J);
    if (an != bn) return bn;
    return !an && a.J < b.J;
  });
}

EnumerateResult enumerate_slot(const synth::Network& host, const std::string& slot, const EnumerateOptions& o) {
  const EnumeratePlan plan = plan_enumeration(host, slot, o);
  EnumerateResult out;
  out.structures = plan.structures;
  out.count = plan.kept.size();
  // Candidates one after another, each GA on the thread pool: the GA's results do not depend on the
  // thread count (optimize.h), so neither does the ranking.
  for (size_t i = 0; i < plan.kept.size(); ++i) {
    out.candidates.push_back(evaluate_candidate(host, slot, plan.kept[i], o));
    if (o.progress) o.progress(i + 1, plan.kept.size());
  }
  rank_candidates(out.candidates);
  return out;
}

}  // namespace isd::search
