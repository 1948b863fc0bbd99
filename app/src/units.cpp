// Units of outputs by dimensional bookkeeping of the output expression's placeholders (units.h).
#include "isd/app/units.h"

#include <ginac/ginac.h>

namespace isd::cli {
namespace {

bool rotational(const synth::Network& net, const std::string& target) {
  for (const auto& b : net.bodies)
    if (target == synth::body_coordinate(b.name, synth::BodyAxis::Pitch) ||
        target == synth::body_coordinate(b.name, synth::BodyAxis::Roll))
      return true;
  return false;
}

std::string unit_of(const synth::Network& net, const synth::Observable& o) {
  const bool rot = o.kind != synth::ObservableKind::Force && rotational(net, o.target);
  switch (o.kind) {
    case synth::ObservableKind::Disp:
      return rot ? "rad" : "m";
    case synth::ObservableKind::Vel:
      return rot ? "rad/s" : "m/s";
    case synth::ObservableKind::Acc:
      return rot ? "rad/s²" : "m/s²";
    case synth::ObservableKind::Force:
      return "N";
  }
  return "";
}

std::string unit_of_output(const synth::Network& net, const GiNaC::ex& expr) {
  const GiNaC::ex e = expr.expand();
  std::string unit;
  GiNaC::ex rest = e;
  for (const auto& [sym, obs] : net.observables) {
    if (!e.has(sym)) continue;
    if (e.degree(sym) != 1 || e.ldegree(sym) < 0) return "";
    const GiNaC::ex c = e.coeff(sym, 1);
    if (!GiNaC::is_a<GiNaC::numeric>(c)) return "";  // a parameter (k·disp is a force, but of what unit is k?)
    const std::string u = unit_of(net, obs);
    if (!unit.empty() && u != unit) return "";
    unit = u;
    rest -= c * sym;
  }
  // Anything left (a constant offset, a parameter) has no unit we know.
  if (unit.empty() || !rest.expand().is_zero()) return "";
  return unit;
}

}  // namespace

std::vector<std::string> output_units(const synth::Network& net) {
  std::vector<std::string> out;
  for (const auto& o : net.outputs) out.push_back(unit_of_output(net, o.expr));
  return out;
}

nlohmann::ordered_json units_json(const synth::Network& net) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  const auto u = output_units(net);
  for (size_t i = 0; i < net.outputs.size(); ++i)
    j[net.outputs[i].name] = u[i].empty() ? nlohmann::ordered_json() : nlohmann::ordered_json(u[i]);
  return j;
}

std::string psd_unit(const std::string& unit) {
  if (unit.empty()) return "";
  const bool compound = unit.find('/') != std::string::npos;
  return (compound ? "(" + unit + ")" : unit) + "²/Hz";
}

}  // namespace isd::cli
