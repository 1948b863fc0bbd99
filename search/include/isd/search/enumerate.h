// isd/search/enumerate.h — the structure search of `isd enumerate` (docs/search.md): every
// series–parallel one-port within a budget of parts, one per admittance family, put into a host
// network's slot, its element values optimised (GA, then the exact-gradient refinement, covariance
// method) and the candidates ranked by the first objective.
//
// No candidate is compiled: each filled network is derived once (synth, GiNaC) and scored through
// numeric_linear_model() (linear_model.h).
#pragma once

#include "isd/model.hpp"
#include "isd/optim/optimize.h"
#include "isd/realise/structures.h"
#include "isd/sim/road.h"
#include "isd/synth/network.h"

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace isd::search {

/// The element-value bounds used when --bounds does not give a kind: springs [100, 500000] N/m,
/// dampers [100, 20000] N·s/m, inerters [1, 1000] kg (those of the shipped literature quarter cars,
/// networks/lit_qc_*.isd; the inerter's lower bound is 1 kg, not 0, because b = 0 in series with
/// another element leaves a node without inertance).
realise::KindBounds default_kind_bounds();

struct EnumerateOptions {
  realise::Budget budget;
  realise::KindBounds bounds = default_kind_bounds();
  sim::RoadSpec road;
  optim::GaOptions ga;  ///< seed, threads, population, generations (progress is ignored)
  bool refine = true;   ///< the exact-gradient Ceres refinement after the GA
  /// Independent GA (+ refinement) runs per candidate, seeds ga.seed, ga.seed + 1, …; the best is
  /// kept. The optima of these families are flat and the refinement stops on its tolerances, so one
  /// run can end visibly short of the family's optimum (docs/search.md).
  unsigned starts = 3;
  optim::RefineOptions refine_options;
  std::uint64_t dedup_seed = 1;  ///< realise::distinct_by_admittance's seed
  /// Fills the objectives, constraints, outputs and baseline of a candidate's problem; `model` is the
  /// candidate's numeric model (parameter and output names as the host network's, plus SLOT.k1, …).
  std::function<void(const Model& model, optim::DesignProblem& problem)> problem;
  /// Called after each candidate (done, total), e.g. for a progress line.
  std::function<void(size_t done, size_t total)> progress;
};

/// One evaluated candidate.
struct Candidate {
  realise::Structure structure;
  std::string text;        ///< realise::structure_text()
  std::string admittance;  ///< Y(s) in the element names (k1, c1, b1, …), canonical text
  std::vector<realise::StructureElement> elements;
  std::vector<double> values;  ///< optimised element values, elements' order (empty if not scored)
  std::vector<std::string> objective_names;
  std::vector<double> objectives;
  std::vector<std::string> output_names;
  std::vector<double> rms;
  double J = 0.0;         ///< the first objective plus the constraint penalty; NaN if not scored
  bool feasible = false;  ///< scored, admissible, every constraint met
  std::string reason;     ///< why not feasible
  std::string network;    ///< the one-port file with the optimised values (realise::structure_network_text)
  std::uint64_t evaluations = 0;
  double derive_seconds = 0.0;    ///< wall time of the derivation and the numeric model (not in results)
  double optimise_seconds = 0.0;  ///< wall time of the GA and the refinement
};

struct EnumerateResult {
  size_t structures = 0;              ///< series–parallel structures within the budget
  size_t count = 0;                   ///< distinct candidates evaluated
  std::vector<Candidate> candidates;  ///< best first: feasible before infeasible, then J, then canonical order
};

/// The candidates of a search, before any is evaluated: what enumerate_slot() runs, exposed so that
/// the candidates can be evaluated one by one elsewhere (isd/distrib: one task per candidate).
struct EnumeratePlan {
  size_t structures = 0;                 ///< series–parallel structures within the budget
  std::vector<realise::Structure> kept;  ///< one per admittance family, canonical (simplest first) order
};
/// Checks the slot, the bounds and the budget (std::invalid_argument) and lists the candidates.
EnumeratePlan plan_enumeration(const synth::Network& host, const std::string& slot, const EnumerateOptions& options);
/// Derives, optimises and scores one candidate in the slot (the same for every caller: it depends on
/// the structure and the options only).
Candidate evaluate_candidate(const synth::Network& host, const std::string& slot, const realise::Structure& structure,
                             const EnumerateOptions& options);
/// Best first: feasible before infeasible, then the lower J; stable, so ties keep the input order.
void rank_candidates(std::vector<Candidate>& candidates);

/// Runs the search on `host` (its slot `slot` empty; --set already applied to its parameters'
/// values). Throws std::invalid_argument for an unknown slot (the message lists the slots), an empty
/// budget or a nonlinear host, synth::Error for a host that cannot be derived.
EnumerateResult enumerate_slot(const synth::Network& host, const std::string& slot, const EnumerateOptions& options);

}  // namespace isd::search
