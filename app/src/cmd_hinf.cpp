// `isd hinf NET [--from INPUT]`: the H∞ norm of the transfer from one input's quantity to every
// output, with the peak's frequency (sim/include/isd/sim/hinf.h, docs/hinf.md).
#include "isd/app/commands.h"
#include "isd/app/common.h"
#include "isd/app/hinf_input.h"
#include "isd/app/sim_args.h"
#include "isd/app/units.h"
#include "isd/support/nearest.h"

#include "isd/sim/hinf.h"
#include "isd/sim/inputs.h"

#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

namespace isd::cli {

int hinf_input_index(const Loaded& l, const std::string& from) {
  const Model& model = l.net.model;
  const std::vector<std::string> names = sim::hinf_input_names(model);
  if (names.empty()) {  // one road: its track, its node or "road" name it
    if (from.empty() || from == "road") return -1;
    for (const auto& r : l.net.network.roads)
      if (from == r.track || from == r.node) return -1;
    throw UsageError("--from '" + from + "': '" + model.name() + "' has one input, its road" +
                     (l.net.network.roads.empty() ? std::string() : " at node '" + l.net.network.roads[0].node + "'"));
  }
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  if (from.empty()) {
    if (names.size() == 1) return 0;
    throw UsageError("'" + model.name() + "' has " + std::to_string(names.size()) + " inputs (" + list +
                     "): choose one with --from INPUT");
  }
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == from) return static_cast<int>(i);
  const std::string near = support::nearest_name(from, names);
  throw UsageError("--from '" + from + "': no such input of '" + model.name() + "'" +
                   (near.empty() ? " (its inputs: " + list + ")" : " (did you mean '" + near + "'?)"));
}

namespace {

using nlohmann::ordered_json;

struct HinfArgs {
  CommonOptions common;
  std::string from;
  double tolerance = 1e-9;
};

int run_hinf(const HinfArgs& a) {
  if (!(a.tolerance >= 1e-13 && a.tolerance <= 0.1)) throw UsageError("--tolerance must be between 1e-13 and 0.1");
  const sim::RoadSpec road = road_from(a.common);
  Loaded l = load_linear(a.common.network, a.common.sets, a.common.fills);
  refuse_signal_inputs(l.net.network, "hinf");
  const Model& model = l.net.model;
  const int input = hinf_input_index(l, a.from);
  sim::HinfOptions o;
  o.tolerance = a.tolerance;
  const sim::HinfResult r = sim::hinf(model, l.params, input, road, o);
  if (!r.ok()) return report_status(r.status, "H-infinity norm of '" + model.name() + "'", r.message);
  for (const auto& note : r.notes) message(note);
  if (r.linearised)
    message("'" + model.name() + "' is nonlinear: these are the norms of its linearisation at the static equilibrium");
  if (a.common.json) {
    ordered_json j;
    j["network"] = model.name();
    j["from"] = r.from;
    j["linearised"] = r.linearised;
    ordered_json h = ordered_json::object(), f = ordered_json::object();
    for (int i = 0; i < model.n_outputs(); ++i) {
      h[model->output_names[i]] = number(r.value[static_cast<size_t>(i)]);
      f[model->output_names[i]] = number(r.frequency_hz[static_cast<size_t>(i)]);
    }
    j["hinf"] = h;
    j["frequency_hz"] = f;
    j["tolerance"] = a.tolerance;
    j["eigen_solves"] = r.eigen_solves;
    if (!r.notes.empty()) j["notes"] = r.notes;
    j["units"] = units_json(l.net.network);
    print_json(j);
  } else {
    std::cout << "output,hinf,frequency_hz\n" << std::setprecision(12);
    for (int i = 0; i < model.n_outputs(); ++i)
      std::cout << model->output_names[i] << ',' << r.value[static_cast<size_t>(i)] << ','
                << r.frequency_hz[static_cast<size_t>(i)] << '\n';
    std::ostringstream s;
    s << "H-infinity norms from " << r.from << " (certified to a relative " << a.tolerance << ", " << r.eigen_solves
      << " Hamiltonian eigenvalue solves)";
    message(s.str());
  }
  return kOk;
}

}  // namespace

Runner add_hinf(CLI::App& app) {
  auto a = std::make_shared<HinfArgs>();
  auto* sub = app.add_subcommand(
      "hinf", "H-infinity norm (peak of |G(jw)|) of every output per unit input, and the peak's frequency");
  add_common_options(*sub, a->common);
  sub->add_option("--from", a->from,
                  "the input: a road track or a force (needed when the network has several; default: the only one)")
      ->type_name("INPUT");
  sub->add_option("--tolerance", a->tolerance,
                  "relative accuracy certified: the norm lies in [value, value*(1 + tol)] (default 1e-9)")
      ->type_name("TOL");
  return [a] { return run_hinf(*a); };
}

}  // namespace isd::cli
