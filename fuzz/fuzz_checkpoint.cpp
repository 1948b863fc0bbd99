// fuzz/fuzz_checkpoint.cpp — libFuzzer target: arbitrary bytes as a checkpoint file's text through
// isd::distrib::read_checkpoint() with a result check of the shape `isd sweep` writes.
// CheckpointMismatch (whose message must name the file, and a line when it is about one) is the only
// acceptable failure; any other exception, a crash, a sanitizer report or a hang is a bug (and
// becomes a test in tests/cli/test_reliability_cli.cpp).
#include "isd/distrib/tasks.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

namespace {

using isd::distrib::Json;

// What `isd sweep` accepts for a point (cli/src/cmd_sweep.cpp): a status 0 … 4, then two RMS values
// that are non-negative (or NaN) and a share, or a message.
void check_point(const Json& t) {
  if (!t.is_object() || !t.contains("status") || !t["status"].is_number_integer())
    throw std::invalid_argument("no status");
  const long long st = t["status"].get<long long>();
  if (st < 0 || st > 4) throw std::invalid_argument("unknown status");
  if (st != 0) {
    if (!t.contains("message") || !t["message"].is_string()) throw std::invalid_argument("no message");
    return;
  }
  if (!t.contains("rms") || !t["rms"].is_array() || t["rms"].size() != 2) throw std::invalid_argument("no rms");
  for (const Json& x : t["rms"])
    if (isd::distrib::decode_double(x) < 0) throw std::invalid_argument("negative");
  if (!t.contains("share")) throw std::invalid_argument("no share");
  (void)isd::distrib::decode_double(t["share"]);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const isd::distrib::CheckpointKey key{"0123456789abcdef", 5, "points"};
  std::string kept;
  try {
    const auto done = isd::distrib::read_checkpoint(text, "fuzz.ckpt", key, check_point, &kept);
    // What was accepted is what would be rewritten: each a task of this command whose result passes.
    for (const auto& [i, r] : done) {
      if (i >= key.tasks) std::abort();
      check_point(r);  // throws (an uncaught exception: a bug) if a bad result got through
    }
    // The rewritten text reads back to the same results.
    if (isd::distrib::read_checkpoint(kept, "fuzz.ckpt", key, check_point) != done) std::abort();
  } catch (const isd::distrib::CheckpointMismatch& e) {
    if (std::strncmp(e.what(), "--checkpoint fuzz.ckpt", 22) != 0) std::abort();
  }
  return 0;
}
