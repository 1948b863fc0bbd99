// isd_model::linear_p: the parameter derivatives of the linearisation, for the covariance gradient.
#include "emit_internal.hpp"
#include "isd/synth/implicit.h"

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace isd::codegen::detail {

Function linear_p_function(const DerivedModel& dm, CacheHoister& em) {
  const isd::synth::ParameterDerivative d_dp(dm);  // through M-form stand-ins too
  exmap at_zero;
  for (const auto& s : dm.states) at_zero[s] = 0;
  for (const auto& s : dm.inputs) at_zero[s] = 0;
  auto block_of = [&](const std::vector<ex>& exprs, const auto& wrt, const char* what) {
    std::vector<ex> lin;  // the raw linearisation, row-major
    for (const auto& e : exprs)
      for (const auto& v : wrt) lin.push_back(e.diff(v).subs(at_zero));
    std::vector<ex> out;
    out.reserve(lin.size() * dm.params.size());
    for (size_t k = 0; k < dm.params.size(); ++k)
      for (size_t i = 0; i < lin.size(); ++i) {
        try {
          out.push_back(em.hoist(d_dp(lin[i], k)));
        } catch (const std::exception& e) {
          throw std::invalid_argument("codegen: model '" + dm.name + "', " + what + " entry " + std::to_string(i) +
                                      " by parameter " + dm.param_names[k] + ": " + e.what());
        }
      }
    return out;
  };
  const std::vector<ex> dA = block_of(dm.rhs, dm.states, "dA");
  const std::vector<ex> dB = block_of(dm.rhs, dm.inputs, "dB");
  const std::vector<ex> dC = block_of(dm.outputs, dm.states, "dC");
  const std::vector<ex> dD = block_of(dm.outputs, dm.inputs, "dD");
  std::string body;
  for (const auto& [lhs, exprs] : {std::pair{"dA", &dA}, {"dB", &dB}, {"dC", &dC}, {"dD", &dD}}) {
    Block blk(em.hot(), "t");
    for (size_t i = 0; i < exprs->size(); ++i)
      blk.assign(std::string(lhs) + "[" + std::to_string(i) + "]", (*exprs)[i]);
    body += blk.code("  ");
  }
  return {
      "ISD_COLD void linear_p(const double* p, const double* cache, double* dA, double* dB, double* dC, double* dD)",
      {"p", "cache", "dA", "dB", "dC", "dD"},
      body};
}

}  // namespace isd::codegen::detail
