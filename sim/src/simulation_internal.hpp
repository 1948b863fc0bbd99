// Private to isd_sim: what the generic RK4 driver (simulation.cpp), the driver of the models'
// fused road kernels (fused.cpp) and the CVODE driver (cvode.cpp) share — the checked plan of a run, the divergence
// message and the batch-means result of one trajectory.
#pragma once

#include "analysis_internal.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace isd::sim::detail {

/// Step counts and constants of one simulation run, checked once.
struct SimPlan {
  double a, g, h, wscale, q0;
  std::uint64_t transient, samples;
  int batches;
};

/// Checks the options (throws std::invalid_argument) and fills `plan`; false with `out` set when the
/// run would exceed the step budget.
bool plan_simulation(const Model& model, const RoadSpec& road, const SimOptions& o, SimPlan& plan, RmsResult& out);

/// Where a scalar run records its time history: every `decimate`-th sample into *th.
struct Recorder {
  int decimate = 1;
  TimeHistory* th = nullptr;
};

/// One trajectory by CVODE (cvode.cpp): the same road, samples and batch sums as the RK4 loop, with
/// the state advanced from one noise breakpoint to the next by BDF at relative tolerance o.rtol.
#ifdef ISD_HAVE_CVODE
RmsResult run_scalar_cvode(const Model& model, const double* p, const double* cache, const SimPlan& P,
                           const SimOptions& o, Recorder* rec);
#else
/// A build without SUNDIALS: choose_integrator never picks CVODE there (kCvodeNotBuilt), so this
/// only keeps the callers' one code path; it refuses with the same reason.
inline RmsResult run_scalar_cvode(const Model&, const double*, const double*, const SimPlan&, const SimOptions&,
                                  Recorder*) {
  RmsResult out = failure(RmsMethod::Simulation, Status::Unsupported, kCvodeNotBuilt);
  out.reason = "cvode-unsupported";
  return out;
}
#endif

/// "simulation of 'NAME' diverged: state S = v at t = … s" (state index n is the road's q).
std::string divergence_message(const Model& model, int j, double value, double t, double transient);

/// The result of one trajectory from its per-batch sums bsum[o·B + b].
RmsResult finish_scalar(const Model& model, const SimPlan& P, const std::vector<double>& bsum);

/// One trajectory through isd_model::simulate_road (fused.cpp).
RmsResult run_scalar_fused(const Model& model, const double* cache, const SimPlan& P, const SimOptions& o);

/// `cnt` members on one road through isd_model::simulate_road_batch (fused.cpp); same contract as
/// the generic batch loop: members that diverge get a message and alive_out[m] = 0.
void run_batch_fused(const Model& model, const double* cache, std::size_t cnt, const SimPlan& P, double blowup,
                     std::uint64_t seed, std::vector<double>& bsum, std::vector<std::string>& message,
                     std::vector<char>& alive_out);

}  // namespace isd::sim::detail
