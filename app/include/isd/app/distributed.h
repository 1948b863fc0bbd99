// The CLI's side of scale-out (docs/scale-out.md): the --checkpoint option, the fingerprint a
// checkpoint is matched on, and the options of distrib::run_tasks for a subcommand.
#pragma once

#include "isd/distrib/tasks.h"
#include "isd/synth/network.h"

#include <CLI/CLI.hpp>

#include <functional>
#include <optional>
#include <string>

namespace isd::cli {

/// Remembers the command line (main() calls it): the fingerprint is made from it.
void set_command_line(int argc, char** argv);

/// Records what `net` was read from (synth::composition_text: the file, every part it `use`s, every
/// fill): load() and parse_filled() call it for every network they return, the baseline included,
/// so that the fingerprint changes whenever any file a result depends on does.
/// `model_hash`, when given, is the hash of the code the generator made for it (isd_model::source_hash):
/// a generator that emits other code for the same file makes another fingerprint.
void note_input(const synth::Network& net, const std::string& model_hash = "");
/// Forgets the recorded networks (the Python module runs many commands in one process).
void clear_inputs();

/// `--checkpoint FILE` on a distributed subcommand.
void add_checkpoint_option(CLI::App& sub, std::optional<std::string>& checkpoint);

/// What a checkpoint must match: isd's version, the command line without --checkpoint, --threads
/// and --json (they do not change the results), the text of every argument that names a file
/// (the network, --baseline, --fill parts) and of `network` (the resolved network file), and the
/// composition of every network loaded so far (note_input: `use`d parts, `baseline FILE`).
std::string command_fingerprint(const std::string& network_path);

/// run_tasks options: progress lines naming `noun`, the checkpoint and the fingerprint.
/// `check` validates each result read back from the checkpoint (RunOptions::check_result).
distrib::RunOptions run_options(const std::string& noun, const std::optional<std::string>& checkpoint,
                                const std::string& network_path,
                                std::function<void(const distrib::Json&)> check = nullptr);

/// For check functions: throws std::invalid_argument unless `j` is an encode_double() value that is
/// non-negative or NaN (an RMS, a time), naming `what`.
double checked_nonnegative(const distrib::Json& j, const std::string& what);
/// Throws std::invalid_argument unless `j` is an object holding `key` (its value returned).
const distrib::Json& checked_field(const distrib::Json& j, const std::string& key);

}  // namespace isd::cli
