// The interpreted model table against the run-time compiled one, for every shipped network and
// example (networks/*.isd, examples/inputs/*.isd; a network with a slot gets the shipped
// parallel strut): A, B, C, D, their parameter derivatives, f, h and the Jacobians, the delays and
// force intensities to 1e-12, the covariance RMS to 1e-12, its gradient, the linear frequency
// responses to 1e-12 (normwise) and H∞ to 1e-10, at seeded random parameter points. Slow: it
// compiles each network once (into a private cache).
#include "check.h"
#include "interpreted_check.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace isd::codegen::test {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> all_network_files() {
  std::vector<std::string> out;
  for (const fs::path& dir : {fs::path(ISD_NETWORKS_DIR), fs::path(ISD_EXAMPLES_DIR) / "inputs"})
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".isd") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

class EveryNetwork : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryNetwork, InterpretedAgreesWithCompiled) {
  const synth::Network net = synth::parse_network_file(GetParam());
  std::vector<std::pair<std::string, std::string>> fills;
  for (const synth::Slot& slot : net.slots) fills.emplace_back(slot.name, "parallel_strut");
  const synth::DerivedModel dm = derive_with_fills(GetParam(), fills);
  const isd::Model compiled = compile_private(dm, "isd-interpreted-compiled");
  compare_interpreted(dm, compiled, interpreted_model(dm), 500 + static_cast<unsigned>(GetParam().size()), 3);
}

INSTANTIATE_TEST_SUITE_P(Interpreted, EveryNetwork, ::testing::ValuesIn(all_network_files()),
                         [](const ::testing::TestParamInfo<std::string>& param) {
                           std::string s = fs::path(param.param).stem().string();
                           for (char& c : s)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return s;
                         });

}  // namespace
}  // namespace isd::codegen::test
