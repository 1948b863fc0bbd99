// parse → derive → emit, once for every caller (isd/codegen/emit_network.h).
#include "isd/codegen/emit_network.h"

#include "isd/synth/derive_linear.h"
#include "isd/synth/progress.h"

#include <chrono>
#include <optional>
#include <string>

#include <utility>

namespace isd::codegen {
namespace {

/// Models from this many states on take a minute or more to emit (docs/codegen.md).
constexpr size_t kLargeStateCount = 100;

EmittedCode emit_parsed(isd::synth::Network net, const EmitOptions& options, isd::synth::Network* network,
                        isd::synth::DerivedModel* derived) {
  isd::synth::DerivedModel dm = options.transfer_functions ? isd::synth::derive(net) : isd::synth::derive_linear(net);
  // The emitter's work grows faster than the derivation's with the state count (a 300-mass chain,
  // 600 states, spends minutes here): a large model says so, and shows that it is still at it.
  std::optional<isd::synth::detail::Heartbeat> heartbeat;
  if (dm.states.size() >= kLargeStateCount) {
    isd::synth::detail::notify("emitting the code of '" + dm.name + "' (" + std::to_string(dm.states.size()) +
                               " states): this may take minutes");
    heartbeat.emplace("emitting the code of '" + dm.name + "'", std::chrono::seconds(10));
  }
  EmittedCode code = emit_model(dm, options);
  if (network != nullptr) *network = std::move(net);
  if (derived != nullptr) *derived = std::move(dm);
  return code;
}

}  // namespace

EmittedCode emit_network_file(const std::string& path, const EmitOptions& options, isd::synth::Network* network,
                              isd::synth::DerivedModel* derived) {
  return emit_parsed(isd::synth::parse_network_file(path), options, network, derived);
}

EmittedCode emit_network(const isd::synth::Network& net, const EmitOptions& options,
                         isd::synth::DerivedModel* derived) {
  return emit_parsed(net, options, nullptr, derived);
}

EmittedCode emit_network_text(const std::string& text, const std::string& file, const EmitOptions& options,
                              isd::synth::Network* network, isd::synth::DerivedModel* derived) {
  return emit_parsed(isd::synth::parse_network(text, file), options, network, derived);
}

}  // namespace isd::codegen
