// The analyses' names and dispatch, and the checks they share (docs/analysis.md). The methods live
// one to a file: covariance.cpp (exact covariance of the linearisation and its gradient, on the
// Lyapunov solver of lyapunov.hpp), equivalent_linearization.cpp, simulation.cpp (the generic RK4
// driver), fused.cpp (the driver of the models' fused road kernels), batch_means.cpp.
//
// All of them see the road through the augmented state z = [x; q] with q̇ = −a q + g w. When the
// dynamics use q̇ (input_order 1) the white noise enters f through B's q̇ column:
//   ẋ = A x + B₀ q + B₁ q̇ = A x + (B₀ − a B₁) q + g B₁ w.
#include "isd/sim/analysis.h"

#include "analysis_internal.hpp"

#include "isd/support/enum_names.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace isd::sim {

// ------------------------------------------------------------------------------------------------
// Names
// ------------------------------------------------------------------------------------------------
constexpr support::EnumName<Status> kStatusNames[] = {{Status::Ok, "ok"},
                                                      {Status::Inadmissible, "inadmissible"},
                                                      {Status::Unstable, "unstable"},
                                                      {Status::Diverged, "diverged"},
                                                      {Status::Unsupported, "unsupported"}};
constexpr support::EnumName<RmsMethod> kRmsMethodNames[] = {
    {RmsMethod::Covariance, "covariance"},
    {RmsMethod::Simulation, "simulation"},
    {RmsMethod::EquivalentLinearization, "equivalent-linearization"}};
constexpr support::EnumName<Integrator> kIntegratorNames[] = {
    {Integrator::Auto, "auto"}, {Integrator::Rk4, "rk4"}, {Integrator::Cvode, "cvode"}};

const char* to_string(Status s) { return support::name_of(kStatusNames, s); }

RmsMethod parse_rms_method(const std::string& name) {
  if (name == "equivalent_linearization") return RmsMethod::EquivalentLinearization;
  if (const auto m = support::value_of(kRmsMethodNames, name)) return *m;
  throw std::invalid_argument("unknown RMS method '" + name +
                              "' (expected covariance, simulation or equivalent-linearization)");
}

const char* to_string(RmsMethod m) { return support::name_of(kRmsMethodNames, m); }

Integrator parse_integrator(const std::string& name) {
  if (const auto i = support::value_of(kIntegratorNames, name)) return *i;
  throw std::invalid_argument("unknown integrator '" + name + "' (expected rk4, cvode or auto)");
}

const char* to_string(Integrator i) { return support::name_of(kIntegratorNames, i); }

RmsResult rms(const Model& model, const std::vector<double>& p, const RoadSpec& road, RmsMethod method,
              const SimOptions& sim, const EqlOptions& eql) {
  switch (method) {
    case RmsMethod::Covariance:
      return rms_covariance(model, p, road);
    case RmsMethod::Simulation:
      return rms_simulation(model, p, road, sim);
    case RmsMethod::EquivalentLinearization:
      if (road.signals)  // isd/sim/signals.h
        return detail::failure(RmsMethod::EquivalentLinearization, Status::Unsupported,
                               "equivalent linearisation does not take signal inputs: use covariance or simulation");
      return rms_equivalent_linearization(model, p, road, eql);
  }
  throw std::invalid_argument("rms: unknown method");
}

namespace detail {

// ------------------------------------------------------------------------------------------------
// Shared checks and scratch space
// ------------------------------------------------------------------------------------------------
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

bool road_order_supported(const Model& model, RmsMethod method, RmsResult& out) {
  if (model->n_roads <= 0 && model->n_forces > 0) {
    // No road, forces only: its inputs are not the one road the single-road routes drive (u = q,
    // q', q''), and reading them as such would write past the model's input arrays.
    out = failure(method, Status::Unsupported,
                  "model '" + model.name() +
                      "' has no road, only force inputs: give its inputs as signals (RoadSpec::signals, "
                      "isd/sim/signals.h), as isd does for every network with 'input' statements");
    return false;
  }
  if (model->input_order >= 2) {
    out = failure(method, Status::Unsupported,
                  "model '" + model.name() +
                      "' uses the road acceleration q'' in its dynamics; under the filtered-white-noise road q' "
                      "contains white noise, so q'' is not defined");
    return false;
  }
  return true;
}

bool prepare_into(const Model& model, const double* p, double* cache, RmsMethod method, RmsResult& out) {
  const int code = model->prepare(p, cache);
  if (code == 0) return true;
  const std::string why = (code > 0 && code <= model->n_reasons) ? model->reasons[code - 1] : "unknown reason";
  out = failure(method, Status::Inadmissible, "design not admissible for '" + model.name() + "': " + why);
  return false;
}

void mark_white_outputs(const Model& model, const double* D, RmsResult& r) {
  for (int o = 0; o < model.n_outputs(); ++o) {
    const bool uses_rate =
        model->output_input_order[o] >= 1 || (D != nullptr && (D[o * 3 + 1] != 0 || D[o * 3 + 2] != 0));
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

}  // namespace detail
}  // namespace isd::sim
