// The CLI's side of scale-out (docs/scale-out.md): the --checkpoint option, the fingerprint a
// checkpoint is matched on, and the options of distrib::run_tasks for a subcommand.
#pragma once

#include "isd/distrib/tasks.h"

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

namespace isd::cli {

/// Remembers the command line (main() calls it): the fingerprint is made from it.
void set_command_line(int argc, char** argv);

/// `--checkpoint FILE` on a distributed subcommand.
void add_checkpoint_option(CLI::App& sub, std::optional<std::string>& checkpoint);

/// What a checkpoint must match: isd's version, the command line without --checkpoint, --threads
/// and --json (they do not change the results), and the text of every argument that names a file
/// (the network, --baseline, --fill parts) and of `network` (the resolved network file).
std::string command_fingerprint(const std::string& network_path);

/// run_tasks options: progress lines naming `noun`, the checkpoint and the fingerprint.
distrib::RunOptions run_options(const std::string& noun, const std::optional<std::string>& checkpoint,
                                const std::string& network_path);

}  // namespace isd::cli
