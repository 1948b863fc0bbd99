// isd/optim/time_domain.h — the time-domain measures of a design problem (docs/optimization.md):
// peak(OUT) = max |OUT(t)|, vdv(OUT) = (∫OUT⁴dt)^¼ and mean_square(OUT) = (1/T)∫OUT²dt over a
// simulation of the network's deterministic inputs alone (step, bump, harmonic, chirp, table and
// `same` of one of them; the stochastic inputs are left out) from rest at t = 0 for T seconds.
//
// Every evaluation runs sim::simulate_signals — the simulation of `isd simulate` — on the compiled
// model at the candidate's parameters: fixed-step RK4 whose steps are split at every kink of a
// signal. The plan (run length T and step dt) is fixed once per problem, so that every candidate is
// measured on the same grid and the measures are smooth in the parameters (which the central
// differences of the refinement need):
//   T  = --duration, else the end of the last event plus the settling time of the starting design
//        (5 time constants of its slowest damped mode, 0.5 s to 30 s), or the end of the shortest
//        table when a table input is present (a run may not outlast a table);
//   dt = --dt, else min(1 ms, 0.1/|λ|max of the starting design, the shortest signal feature / 50).
// Cost is bounded: a plan above kMaxTimeDomainSteps steps is refused when the problem is built. A
// candidate whose linearisation has a growing mode is scored as unstable, one for which RK4 is
// unstable at dt as unsupported ("step-too-large"), one whose simulation diverges as diverged —
// never a crash, never a NaN.
#pragma once

#include "isd/model.hpp"
#include "isd/sim/analysis.h"
#include "isd/sim/road.h"
#include "isd/sim/signals.h"

#include <optional>
#include <string>
#include <vector>

namespace isd::optim {

/// Steps of dt one evaluation may take at most (a plan above it is refused).
inline constexpr double kMaxTimeDomainSteps = 2e6;

/// What the user fixed (the CLI's --duration and --dt); unset: the defaults of the header comment.
struct TimeDomainOptions {
  std::optional<double> duration_s;
  std::optional<double> dt_s;
};

/// The run every evaluation makes.
struct TimeDomainPlan {
  sim::InputSet inputs;   ///< the deterministic inputs alone (`same` indices renumbered)
  double duration_s = 0;  ///< T
  double dt_s = 0;        ///< the RK4 step
  std::string how;        ///< how T and dt were chosen (for messages and docs)
};

/// The deterministic inputs of `set` (an input whose `same` chain ends at a stochastic one is
/// stochastic too). Empty when there are none.
sim::InputSet deterministic_inputs(const sim::InputSet& set);

/// The plan for a model driven by road.signals at the starting design p. Throws
/// std::invalid_argument when the network has no deterministic input, when a given duration or dt
/// is not positive or finite, or when the plan needs more than kMaxTimeDomainSteps steps.
TimeDomainPlan plan_time_domain(const Model& model, const std::vector<double>& p, const sim::RoadSpec& road,
                                const TimeDomainOptions& options = {});

/// The measures of one design.
struct TimeDomainMeasures {
  sim::Status status = sim::Status::Ok;
  std::string message, reason;
  std::vector<double> peak, vdv, mean_square;  ///< per model output
  bool ok() const { return status == sim::Status::Ok; }
};

/// Simulates the model at p over the plan (never throws: trouble is the status).
TimeDomainMeasures time_domain_measures(const Model& model, const std::vector<double>& p, const sim::RoadSpec& road,
                                        const TimeDomainPlan& plan);

}  // namespace isd::optim
