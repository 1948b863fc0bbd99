// The CLI's side of scale-out: see distributed.h.
#include "isd/app/distributed.h"

#include "isd/support/files.h"
#include "isd/synth/compose.h"

#include <filesystem>
#include <mutex>
#include <utility>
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

// Every network this process loaded, as (file, composition text): the files it read, parts
// included. Guarded: Python may load networks from several threads.
std::mutex& inputs_mutex() {
  static std::mutex m;
  return m;
}
std::vector<std::pair<std::string, std::string>>& inputs() {
  static std::vector<std::pair<std::string, std::string>> v;
  return v;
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

void note_input(const synth::Network& net, const std::string& model_hash) {
  std::string text = synth::composition_text(net);
  if (!model_hash.empty()) text += "\n\x01model " + model_hash;
  std::lock_guard<std::mutex> lock(inputs_mutex());
  for (const auto& [file, t] : inputs())
    if (file == net.file && t == text) return;
  inputs().emplace_back(net.file, std::move(text));
}

void clear_inputs() {
  std::lock_guard<std::mutex> lock(inputs_mutex());
  inputs().clear();
}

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
  // What the loaded networks read: every `use`d part (wherever ISD_PARTS_DIR found it), the
  // `baseline FILE`, the --fill parts, each framed by its length so no two sets give one text.
  std::lock_guard<std::mutex> lock(inputs_mutex());
  for (const auto& [file, t] : inputs())
    text += "\n\x01network " + std::to_string(file.size()) + " " + file + " " + std::to_string(t.size()) + "\n" + t;
  return text;
}

double checked_nonnegative(const distrib::Json& j, const std::string& what) {
  double v = 0;
  try {
    v = distrib::decode_double(j);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(what + ": " + e.what());
  }
  if (v < 0) throw std::invalid_argument(what + " is negative");
  return v;
}

const distrib::Json& checked_field(const distrib::Json& j, const std::string& key) {
  if (!j.is_object()) throw std::invalid_argument("not a JSON object");
  const auto it = j.find(key);
  if (it == j.end()) throw std::invalid_argument("no \"" + key + "\"");
  return *it;
}

distrib::RunOptions run_options(const std::string& noun, const std::optional<std::string>& checkpoint,
                                const std::string& network_path, std::function<void(const distrib::Json&)> check) {
  distrib::RunOptions o;
  o.noun = noun;
  if (checkpoint) {
    if (checkpoint->empty()) throw std::invalid_argument("--checkpoint needs a file name");
    o.checkpoint = *checkpoint;
  }
  o.fingerprint = command_fingerprint(network_path);
  o.check_result = std::move(check);
  return o;
}

}  // namespace isd::cli
