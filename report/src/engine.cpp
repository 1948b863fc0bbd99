// Model loading and build versions.
#include "engine.h"

#include "isd/reference/reference.h"

#include <ceres/version.h>
#include <Eigen/Core>

#include <stdexcept>

#ifndef ISD_VERSION_STRING
#define ISD_VERSION_STRING "unknown"
#endif

namespace isd::report::detail {

LoadedModel load_model(const std::string& name) {
  // TODO(report): switch to codegen's load_network once it lands; the reference is the fallback.
  const isd_model* m = isd_reference_model(name.c_str());
  if (m == nullptr) throw std::runtime_error("no model for shipped network '" + name + "'");
  return {Model(m), "reference (hand-written, reference/)"};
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
