// Model loading and build versions.
#include "engine.h"

#include "isd/reference/reference.h"

#include "isd/codegen/loader.h"

#include <ceres/version.h>
#include <Eigen/Core>

#include <stdexcept>

#ifndef ISD_VERSION_STRING
#define ISD_VERSION_STRING "unknown"
#endif

namespace isd::report::detail {

LoadedModel load_model(const std::string& name) {
  std::string why;
  // The real pipeline: networks/NAME.isd → synth → codegen → built-in table or compiled object.
  try {
    codegen::LoadedNetwork ln = codegen::load_network(name);
    return {ln.model, "networks/" + name + ".isd via synth + codegen (" + ln.origin + ")"};
  } catch (const std::exception& e) {
    why = e.what();
  }
  // Fallback only: the hand-written model of the same network (reference/).
  const isd_model* m = isd_reference_model(name.c_str());
  if (m == nullptr) throw std::runtime_error("cannot load shipped network '" + name + "': " + why);
  return {Model(m), "hand-written reference model (loading the network failed: " + why + ")"};
}

std::map<std::string, std::string> build_versions() {
  std::map<std::string, std::string> v;
  v["isd"] = ISD_VERSION_STRING;
#if defined(__clang__)
  v["compiler"] = std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  v["compiler"] = std::string("g++ ") + __VERSION__;
#endif
  v["eigen"] = std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
               std::to_string(EIGEN_MINOR_VERSION);
  v["ceres"] = CERES_VERSION_STRING;
  v["cxx_standard"] = std::to_string(__cplusplus);
  return v;
}

}  // namespace isd::report::detail
