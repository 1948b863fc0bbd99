// Shared fixtures of the optimiser tests: the reference models and the paper's design problems.
#pragma once

#include "isd/optim/optimize.h"
#include "isd/reference/reference.h"

#include <stdexcept>
#include <string>

namespace isd::optim::test {

inline Model reference(const char* name) {
  const isd_model* m = isd_reference_model(name);
  if (m == nullptr) throw std::runtime_error(std::string("no reference model ") + name);
  return Model(m);
}

inline std::vector<double> with(const Model& m, std::vector<double> p, const std::string& name, double v) {
  p[static_cast<size_t>(m.param_index(name))] = v;
  return p;
}

/// The paper's linear problem for `network` (k1, b, c over Table 2's bounds) against the passive
/// reference with its defaults, covariance method, class C at 20 m/s.
inline DesignProblem paper_problem(const char* network) {
  DesignProblem P;
  P.model = reference(network);
  P.base_params = P.model.defaults();
  P.base_params = with(P.model, P.base_params, "eps", 0.0);
  P.base_params = with(P.model, P.base_params, "k3", 0.0);
  P.variables = {make_variable(P.model, "k1", 0, 30000), make_variable(P.model, "b", 0, 300),
                 make_variable(P.model, "c", 0, 3000)};
  P.baseline_model = reference("passive");
  P.baseline_params = P.baseline_model.defaults();
  return P;
}

}  // namespace isd::optim::test
