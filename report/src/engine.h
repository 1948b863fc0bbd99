// Internal to isd_report: loading the shipped networks and naming the tools a run used.
#pragma once

#include "isd/model.hpp"

#include <map>
#include <string>

namespace isd::report::detail {

/// A shipped network, compiled. `source` says where the model came from.
struct LoadedModel {
  Model model;
  std::string source;
};
/// Load a shipped network by name ("passive", "parallel_isd", "series_isd"): the codegen loader
/// (the network file → derived → compiled model) first, the hand-written reference model only if
/// that fails (the reason is kept in `source`). Throws std::runtime_error if neither works.
LoadedModel load_model(const std::string& name);

/// Versions of the libraries and compiler this build used, for summary.json.
std::map<std::string, std::string> build_versions();

}  // namespace isd::report::detail
