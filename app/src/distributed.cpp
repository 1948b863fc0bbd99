// The CLI's side of scale-out: see distributed.h.
#include "isd/app/distributed.h"

#include "isd/support/files.h"

#include <filesystem>
#include <vector>

#ifndef ISD_VERSION
#define ISD_VERSION "unknown"
#endif

namespace isd::cli {
namespace {

std::vector<std::string>& command_line() {
  static std::vector<std::string> args;
  return args;
}

// The text of a file the command reads, when `arg` (or the part after '=' of NAME=FILE) names one.
void append_file_text(const std::string& arg, std::string& out) {
  namespace fs = std::filesystem;
  for (const std::string& candidate :
       {arg, arg.find('=') == std::string::npos ? std::string() : arg.substr(arg.find('=') + 1)}) {
    std::error_code ec;
    if (candidate.empty() || !fs::is_regular_file(candidate, ec)) continue;
    try {
      out += "\n--- " + candidate + "\n" + support::read_input_file(candidate);
    } catch (const std::exception&) {
      // Unreadable here: the command itself reports it.
    }
  }
}

}  // namespace

void set_command_line(int argc, char** argv) { command_line().assign(argv + 1, argv + argc); }

void add_checkpoint_option(CLI::App& sub, std::optional<std::string>& checkpoint) {
  sub.add_option("--checkpoint", checkpoint,
                 "record finished tasks in FILE; rerunning the same command resumes from it (docs/scale-out.md)")
      ->type_name("FILE");
}

std::string command_fingerprint(const std::string& network_path) {
  std::string text = std::string("isd ") + ISD_VERSION;
  std::vector<std::string> kept;
  const std::vector<std::string>& args = command_line();
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--checkpoint" || a == "--threads") {
      ++i;  // and its value
      continue;
    }
    if (a.rfind("--checkpoint=", 0) == 0 || a.rfind("--threads=", 0) == 0 || a == "--json") continue;
    kept.push_back(a);
    text += '\0' + a;
  }
  append_file_text(network_path, text);
  for (const std::string& a : kept) append_file_text(a, text);
  return text;
}

distrib::RunOptions run_options(const std::string& noun, const std::optional<std::string>& checkpoint,
                                const std::string& network_path) {
  distrib::RunOptions o;
  o.noun = noun;
  if (checkpoint) {
    if (checkpoint->empty()) throw std::invalid_argument("--checkpoint needs a file name");
    o.checkpoint = *checkpoint;
  }
  o.fingerprint = command_fingerprint(network_path);
  return o;
}

}  // namespace isd::cli
