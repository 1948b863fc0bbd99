// `isd draw NET [--fill SLOT=FILE] -o FILE.svg`: the mechanical schematic of a network (docs/draw.md).
#include "isd/app/commands.h"
#include "isd/app/common.h"

#include "isd/draw/schematic.h"
#include "isd/synth/network.h"

#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace isd::cli {
namespace {

struct DrawArgs {
  std::string network;
  std::string out;
  std::vector<std::string> fills;
  bool no_values = false;
};

int run_draw(const DrawArgs& a) {
  const std::string path = resolve(a.network);
  const synth::Network net = parse_filled(path, a.fills);  // an unfilled slot is drawn as a dashed box
  draw::SchematicOptions options;
  options.values = !a.no_values;
  draw::SchematicCounts counts;
  const std::string svg = draw::schematic_svg(net, options, &counts);
  if (a.out == "-") {
    std::cout << svg;
    return kOk;
  }
  write_file_atomic(a.out, svg);
  message("wrote " + a.out + " (" + std::to_string(counts.masses) + " masses, " + std::to_string(counts.springs) +
          " springs, " + std::to_string(counts.dampers) + " dampers, " + std::to_string(counts.inerters) +
          " inerters)");
  return kOk;
}

}  // namespace

Runner add_draw(CLI::App& app) {
  auto a = std::make_shared<DrawArgs>();
  auto* sub = app.add_subcommand("draw", "the mechanical schematic of a network as SVG");
  sub->add_option("network", a->network, "network file (.isd) or shipped network name")->required();
  sub->add_option("-o,--out", a->out, "the SVG file to write ('-' for standard output)")
      ->required()
      ->type_name("FILE.svg");
  sub->add_option("--fill", a->fills, "fill the network's slot SLOT with a one-port file or shipped part (repeatable)")
      ->type_name("SLOT=FILE");
  sub->add_flag("--no-values", a->no_values, "label elements by name only (no values at the defaults)");
  return [a] { return run_draw(*a); };
}

}  // namespace isd::cli
