// The paper's GA (pagmo2 sga) and NSGA-II (pagmo2 nsga2), with parallel, deterministic scoring.
#include "isd/optim/optimize.h"

#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/algorithms/sga.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/rng.hpp>
#include <pagmo/utils/generic.hpp>
#include <pagmo/utils/multi_objective.hpp>

#include <atomic>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <tuple>

namespace isd::optim {

namespace {

// How an infeasible scoring is counted: its status, and the analysis's named reason when it has one
// ("unsupported (step-too-large)"), so that "no admissible design" says what to change.
std::string reason_key(const Score& s) {
  std::string k = sim::to_string(s.status);
  if (!s.reason.empty()) k += " (" + s.reason + ")";
  return k;
}

// State shared by every copy pagmo makes of the problem.
struct Shared {
  const Scorer* scorer = nullptr;
  bool multi = false;  // NSGA-II objectives instead of J
  // NSGA-II on the three ratios of the paper's outputs (a problem with fewer than two objectives),
  // else on the problem's objectives.
  bool ratio_mode = true;
  unsigned nobj = 1;
  unsigned threads = 1;
  std::atomic<std::uint64_t> evaluations{0};
  std::atomic<std::uint64_t> infeasible{0};
  std::map<std::string, std::uint64_t> reasons;  // infeasible scorings by status (under mutex)
  // sga replay (see run_sga_generation): record offspring instead of scoring them, then answer
  // fitness calls from the pre-scored cache.
  bool recording = false;
  std::vector<pagmo::vector_double> recorded;
  std::map<pagmo::vector_double, Score> cache;
  std::mutex mutex;
  // NSGA-II: the J of every scored decision vector, for the progress report.
  std::map<pagmo::vector_double, double> j_of;
  // The best feasible-or-not design ever scored, in scoring order (deterministic).
  bool have_best = false;
  std::vector<double> best_x;
  Score best;
  // Every scoring in scoring order (deterministic): where the multi-start refinement picks its
  // starts (OptimizeResult::archive_x).
  std::vector<std::vector<double>> archive_x;
  std::vector<double> archive_J;

  pagmo::vector_double fitness_of(const Score& s) const {
    if (!multi) return {s.J};
    if (!s.feasible()) return pagmo::vector_double(nobj, s.J);
    // The penalty of a violated constraint (the paper's "no worse than the baseline" included) is
    // added to every objective, so that any design meeting the constraints dominates any that
    // does not, and the search never keeps a violating design as a good compromise.
    pagmo::vector_double f = ratio_mode ? s.ratios : s.objectives;
    for (double& v : f) v += s.constraint_penalty;
    return f;
  }

  void account(const std::vector<pagmo::vector_double>& xs, const std::vector<Score>& scores) {
    evaluations += xs.size();
    for (size_t i = 0; i < xs.size(); ++i) {
      if (!scores[i].feasible()) {
        ++infeasible;
        ++reasons[reason_key(scores[i])];
      }
      if (multi) j_of[xs[i]] = scores[i].J;
      archive_x.push_back(xs[i]);
      archive_J.push_back(scores[i].J);
      if (!have_best || scores[i].J < best.J) {
        have_best = true;
        best_x = xs[i];
        best = scores[i];
      }
    }
  }

  // The counts of a finished (or interrupted) run.
  void finish(OptimizeResult& res) const {
    if (stop_requested()) res.interrupted = true;
    res.evaluations = evaluations.load();
    res.infeasible = infeasible.load();
    res.infeasible_reasons = reasons;
    res.archive_x = archive_x;
    res.archive_J = archive_J;
  }

  std::vector<Score> score_batch(const std::vector<pagmo::vector_double>& xs) {
    std::vector<Score> scores = scorer->score_all(xs, threads);
    std::lock_guard<std::mutex> lock(mutex);
    account(xs, scores);
    return scores;
  }
};

struct Udp {
  std::shared_ptr<Shared> shared;

  pagmo::vector_double fitness(const pagmo::vector_double& x) const {
    Shared& S = *shared;
    {
      std::lock_guard<std::mutex> lock(S.mutex);
      if (S.recording) {
        S.recorded.push_back(x);
        return pagmo::vector_double(S.multi ? S.nobj : 1u, 0.0);
      }
      auto it = S.cache.find(x);
      if (it != S.cache.end()) return S.fitness_of(it->second);
    }
    // A cache miss (should not happen with the replay): score it here, still deterministically.
    const Score s = S.scorer->score(x);
    std::lock_guard<std::mutex> lock(S.mutex);
    S.account({x}, {s});
    return S.fitness_of(s);
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    pagmo::vector_double lo, hi;
    for (const auto& v : shared->scorer->problem().variables) {
      lo.push_back(v.lo);
      hi.push_back(v.hi);
    }
    return {lo, hi};
  }
  pagmo::vector_double::size_type get_nobj() const { return shared->multi ? shared->nobj : 1u; }
  std::string get_name() const { return "isd suspension design"; }
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::basic; }
};

// Batch fitness evaluator: the whole population through Scorer::score_all (our own thread pool).
struct Bfe {
  pagmo::vector_double operator()(const pagmo::problem& prob, const pagmo::vector_double& dvs) const {
    const Udp* udp = prob.extract<Udp>();
    if (udp == nullptr) throw std::invalid_argument("isd Bfe used on a foreign problem");
    const size_t n = prob.get_nx();
    std::vector<pagmo::vector_double> xs(dvs.size() / n);
    for (size_t i = 0; i < xs.size(); ++i)
      xs[i].assign(dvs.begin() + static_cast<long>(i * n), dvs.begin() + static_cast<long>((i + 1) * n));
    const std::vector<Score> scores = udp->shared->score_batch(xs);
    pagmo::vector_double out;
    for (const auto& s : scores) {
      const auto f = udp->shared->fitness_of(s);
      out.insert(out.end(), f.begin(), f.end());
    }
    return out;
  }
  std::string get_name() const { return "isd deterministic parallel scorer"; }
};

// An initial population scored in one parallel batch. Decision vectors come from pagmo's own
// uniform sampler with a seeded engine, so they do not depend on the thread count.
pagmo::population initial_population(Udp udp, unsigned size, unsigned seed) {
  pagmo::problem prob{udp};
  pagmo::population pop{prob, pagmo::bfe{Bfe{}}, size, seed};
  return pop;
}

unsigned resolve_threads(unsigned t) { return t == 0 ? std::max(1u, std::thread::hardware_concurrency()) : t; }

}  // namespace

NoAdmissibleDesign::NoAdmissibleDesign(std::uint64_t evaluations, const std::map<std::string, std::uint64_t>& reasons)
    : std::runtime_error([&] {
        std::string s = "no admissible design was found: " + std::to_string(evaluations) + " designs evaluated";
        for (const auto& [why, count] : reasons) s += ", " + std::to_string(count) + " " + why;
        return s;
      }()) {}

OptimizeResult optimize_paper_ga(const DesignProblem& problem, const GaOptions& o) {
  if (o.population < 2) throw std::invalid_argument("paper-ga: population must be at least 2");
  if (!(o.crossover_probability >= 0 && o.crossover_probability <= 1))
    throw std::invalid_argument("paper-ga: crossover probability must be in [0, 1]");
  if (!(o.mutation_probability >= 0 && o.mutation_probability <= 1))
    throw std::invalid_argument("paper-ga: mutation probability must be in [0, 1]");
  clear_stop();
  const Scorer scorer(problem);
  auto shared = std::make_shared<Shared>();
  shared->scorer = &scorer;
  shared->threads = resolve_threads(o.threads);
  const double n = static_cast<double>(problem.variables.size());
  const double m =
      o.per_individual_mutation ? 1.0 - std::pow(1.0 - o.mutation_probability, 1.0 / n) : o.mutation_probability;
  // One generation per evolve() call, so that progress and interruption happen between generations;
  // the algorithm object keeps its random engine across calls.
  pagmo::sga algo(1u, o.crossover_probability, o.eta_c, m, o.eta_m, o.tournament_size, "sbx", "polynomial",
                  "tournament", o.seed);
  pagmo::population pop = initial_population(Udp{shared}, o.population, o.seed);

  OptimizeResult res;
  res.algorithm = "paper-ga";
  auto report = [&](unsigned gen) {
    res.history.push_back(shared->best.J);
    if (o.progress) o.progress({gen, shared->evaluations.load(), shared->best.J});
  };
  report(0);
  for (unsigned g = 1; g <= o.generations; ++g) {
    if (stop_requested()) {
      res.interrupted = true;
      break;
    }
    // Replay: sga's offspring depend only on the parents' fitness and its random engine, so a copy
    // of the algorithm run on a recording problem yields exactly the children the real run will
    // make. Those are scored in one parallel batch; the real run then reads them from the cache.
    {
      pagmo::sga probe = algo;
      shared->recording = true;
      shared->recorded.clear();
      (void)probe.evolve(pop);
      shared->recording = false;
    }
    std::vector<pagmo::vector_double> xs = shared->recorded;
    const std::vector<Score> scores = shared->score_batch(xs);
    shared->cache.clear();
    for (size_t i = 0; i < xs.size(); ++i) shared->cache.emplace(xs[i], scores[i]);
    pop = algo.evolve(pop);
    res.generations = g;
    report(g);
  }
  shared->finish(res);
  // The best of all-infeasible scorings has no RMS values: there is nothing to report.
  if (!shared->have_best || !shared->best.feasible()) throw NoAdmissibleDesign(res.evaluations, res.infeasible_reasons);
  fill_result_from_score(res, scorer, shared->best_x, shared->best);
  return res;
}

OptimizeResult optimize_nsga2(const DesignProblem& problem, const Nsga2Options& o) {
  if (o.population < 8 || o.population % 4 != 0)
    throw std::invalid_argument("nsga2: population must be a multiple of 4 and at least 8, got " +
                                std::to_string(o.population));
  clear_stop();
  const Scorer scorer(problem);
  auto shared = std::make_shared<Shared>();
  shared->scorer = &scorer;
  shared->multi = true;
  shared->ratio_mode = scorer.objectives().size() < 2;
  if (shared->ratio_mode && (problem.outputs.size() != 3 || scorer.baseline_rms().size() != 3))
    throw std::invalid_argument("nsga2: give two or more objectives, or outputs BA, SWS, DTL and their baseline");
  shared->nobj = shared->ratio_mode ? 3u : static_cast<unsigned>(scorer.objectives().size());
  shared->threads = resolve_threads(o.threads);
  const double n = static_cast<double>(problem.variables.size());
  const double m = o.mutation_probability < 0 ? 1.0 / n : o.mutation_probability;
  pagmo::nsga2 algo(1u, o.crossover_probability, o.eta_c, m, o.eta_m, o.seed);
  algo.set_bfe(pagmo::bfe{Bfe{}});
  pagmo::population pop = initial_population(Udp{shared}, o.population, o.seed);

  OptimizeResult res;
  res.algorithm = "nsga2";
  // Best J in the current population (every member was scored through Shared::account).
  auto best_j = [&] {
    double best = INFINITY;
    std::lock_guard<std::mutex> lock(shared->mutex);
    for (const auto& x : pop.get_x()) {
      const auto it = shared->j_of.find(x);
      if (it != shared->j_of.end()) best = std::min(best, it->second);
    }
    return best;
  };
  auto report = [&](unsigned gen) {
    const double b = best_j();
    res.history.push_back(b);
    if (o.progress) o.progress({gen, shared->evaluations.load(), b});
  };
  report(0);
  for (unsigned g = 1; g <= o.generations; ++g) {
    if (stop_requested()) {
      res.interrupted = true;
      break;
    }
    pop = algo.evolve(pop);
    res.generations = g;
    report(g);
  }
  shared->finish(res);

  // The front: the non-dominated members of the final population among those with RMS values,
  // on the penalised objectives, so it holds feasible members only whenever the population has
  // one. Feasibility is decided by rescoring (a feasible design with large constraint penalties
  // can exceed kInfeasibleScore); every infeasible member left off the front is counted by reason.
  const auto& X = pop.get_x();
  res.final_population = static_cast<unsigned>(X.size());
  const std::vector<Score> all = scorer.score_all(X, shared->threads);
  std::vector<pagmo::vector_double> scored_f;
  std::vector<size_t> scored_i;
  for (size_t i = 0; i < X.size(); ++i)
    if (all[i].feasible()) {
      scored_f.push_back(shared->fitness_of(all[i]));
      scored_i.push_back(i);
    }
  if (scored_f.empty()) throw NoAdmissibleDesign(res.evaluations, res.infeasible_reasons);
  const auto fronts = std::get<0>(pagmo::fast_non_dominated_sorting(scored_f));
  std::vector<bool> on_front(X.size(), false);
  for (auto k : fronts.front()) on_front[scored_i[k]] = true;
  double best = INFINITY;
  size_t best_i = 0;
  for (size_t i = 0; i < X.size(); ++i) {
    std::string category;
    std::string why = pareto_reason(all[i], problem.outputs, &category);
    if (category == "engineering constraint" && !all[i].satisfied.empty()) {
      why = "constraint violated:";  // name them: the Score knows which
      for (size_t k = 0; k < all[i].satisfied.size() && k < scorer.constraints().size(); ++k)
        if (!all[i].satisfied[k])
          why += " " + scorer.constraints()[k].text + " (" + std::to_string(all[i].constraint_value[k]) + " vs " +
                 std::to_string(all[i].constraint_bound[k]) + ")";
    }
    if (!on_front[i]) {
      if (!why.empty()) ++res.pareto_dropped[category];
      continue;
    }
    ParetoPoint pp;
    pp.x = X[i];
    for (size_t v = 0; v < problem.variables.size(); ++v) pp.params[problem.variables[v].name] = pp.x[v];
    pp.rms = all[i].rms;
    pp.ratios = all[i].ratios;
    pp.J = all[i].J;
    pp.objectives = all[i].objectives;
    pp.feasible = why.empty();
    pp.reason = why;
    if (pp.J < best) {
      best = pp.J;
      best_i = i;
    }
    res.pareto.push_back(std::move(pp));
  }
  fill_result_from_score(res, scorer, X[best_i], all[best_i]);
  return res;
}

std::string pareto_reason(const Score& s, const std::vector<std::string>& outputs, std::string* category) {
  auto set = [&](const char* c) {
    if (category != nullptr) *category = c;
  };
  set("");
  if (!s.feasible()) {
    set(sim::to_string(s.status));
    return std::string(sim::to_string(s.status)) + (s.message.empty() ? "" : ": " + s.message);
  }
  if (s.parts.worse_than_passive) {
    set("worse than baseline");
    std::string w = "worse than the baseline in";
    for (size_t k = 0; k < s.ratios.size(); ++k)
      if (s.ratios[k] > 1.0)
        w += " " + (k < outputs.size() ? outputs[k] : std::to_string(k)) + " (ratio " + std::to_string(s.ratios[k]) +
             ")";
    return w;
  }
  if (s.constraint_penalty > 0.0) {
    set("engineering constraint");
    return "engineering constraint violated (penalty " + std::to_string(s.constraint_penalty) + ")";
  }
  return "";
}

}  // namespace isd::optim
