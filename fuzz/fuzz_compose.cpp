// fuzz/fuzz_compose.cpp — libFuzzer target for the composition path: one input is several virtual
// network files, read through `use` (with its cycles, depth and size limits), `slot` filled as
// --fill does, and `baseline FILE`, then derived when small. isd::synth::Error (and, for a fill,
// std::invalid_argument) are the only acceptable failures; any other exception, a crash, a sanitizer
// report or a hang is a bug (and becomes a test in tests/synth/test_compose.cpp).
//
// Input format: the main file's text, then for each further file a line "--- NAME" and its text.
// NAME is kept to [a-z0-9_] (at most 12 characters) and gets ".isd"; the files are written to a
// private directory made once per process, so `use NAME.isd …`, `baseline NAME.isd` and slot fills
// find one another. The seeds in fuzz/compose-seeds/ show the shape.
#include "isd/synth/compose.h"
#include "isd/synth/derive_linear.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <utility>
#include <vector>

namespace {

namespace fs = std::filesystem;

constexpr size_t kMaxFiles = 8;
constexpr size_t kMaxDerivedElements = 40;

const fs::path& directory() {
  static const fs::path dir = [] {
    std::string t = (fs::temp_directory_path() / "isd-fuzz-compose-XXXXXX").string();
    if (::mkdtemp(t.data()) == nullptr) std::abort();
    return fs::path(t);
  }();
  return dir;
}

// Every message must name a file of the input (or a limit's variable): "DIR/NAME.isd:…: error: …".
void check_message(const std::exception& e) {
  const std::string w = e.what();
  if (w.rfind(directory().string() + "/", 0) != 0 && w.rfind("ISD_MAX_", 0) != 0) std::abort();
  if (w.find("error: ") == std::string::npos) std::abort();
}

std::string file_name(const std::string& raw) {
  std::string n;
  for (const char c : raw)
    if (((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_') && n.size() < 12) n += c;
  return (n.empty() ? "part" : n) + ".isd";
}

/// (name, text) of every virtual file; the main file first.
std::vector<std::pair<std::string, std::string>> split(const std::string& input) {
  std::vector<std::pair<std::string, std::string>> files{{"main.isd", ""}};
  size_t pos = 0;
  while (pos <= input.size()) {
    size_t end = input.find('\n', pos);
    if (end == std::string::npos) end = input.size();
    const std::string line = input.substr(pos, end - pos);
    if (line.rfind("--- ", 0) == 0 && files.size() < kMaxFiles)
      files.emplace_back(file_name(line.substr(4)), "");
    else
      files.back().second += line + (end < input.size() ? "\n" : "");
    if (end == input.size()) break;
    pos = end + 1;
  }
  return files;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // Small limits keep one input within the fuzzer's timeout; the limits' own checks are exercised
  // all the same (an exponential `use` reaches 200 elements with a few files).
  ::setenv("ISD_MAX_USE_DEPTH", "12", 1);
  ::setenv("ISD_MAX_ELEMENTS", "200", 1);
  ::setenv("ISD_MAX_PARTS", "100", 1);
  ::setenv("ISD_MAX_PARAMS", "200", 1);
  ::setenv("ISD_MAX_STATEMENTS", "2000", 1);
  ::setenv("ISD_MAX_STATES", "40", 1);
  ::setenv("ISD_PARTS_DIR", directory().c_str(), 1);  // shipped-part names resolve here too
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<std::pair<std::string, std::string>> files =
      split(std::string(reinterpret_cast<const char*>(data), size));
  const fs::path& dir = directory();
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) fs::remove(e.path(), ec);
  for (const auto& [name, text] : files) std::ofstream(dir / name, std::ios::binary) << text;

  isd::synth::Network net;
  try {
    net = isd::synth::parse_network_file((dir / "main.isd").string());
  } catch (const isd::synth::Error& e) {
    check_message(e);
    return 0;
  }
  // Each slot filled with the files in turn, as `--fill SLOT=FILE` (nested slots as they appear).
  for (size_t k = 1; k < files.size() && !net.slots.empty(); ++k) {
    try {
      isd::synth::fill_slot_from_file(net, net.slots.front().name, (dir / files[k].first).string());
    } catch (const isd::synth::Error& e) {
      check_message(e);
    } catch (const std::invalid_argument&) {
      // An unknown slot or part file: the CLI's usage error.
    }
  }
  if (!net.baseline_file.empty()) {
    try {
      fs::path p(net.baseline_file);
      if (p.is_relative()) p = fs::path(net.file).parent_path() / p;
      (void)isd::synth::parse_network_file(p.string());
    } catch (const isd::synth::Error& e) {
      check_message(e);
    }
  }
  if (net.elements.size() <= kMaxDerivedElements) {
    try {
      (void)isd::synth::derive_linear(net);
    } catch (const isd::synth::Error& e) {
      check_message(e);
    }
  }
  return 0;
}
