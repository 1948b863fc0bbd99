// The checkpoint of run_tasks(): a header line, then one JSON line per finished task.
#include "checkpoint.h"

#include "isd/support/files.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace isd::distrib {
namespace {

constexpr int kFormatVersion = 1;
constexpr std::uintmax_t kMaxCheckpointBytes = std::uintmax_t{1} << 32;  // 4 GiB

Json header_json(const CheckpointKey& key) {
  Json h;
  h["isd_checkpoint"] = kFormatVersion;
  h["fingerprint"] = key.fingerprint;
  h["tasks"] = key.tasks;
  h["noun"] = key.noun;
  return h;
}

// A header field as text for the mismatch message, whatever its JSON type.
std::string field_text(const Json& h, const char* name) {
  if (!h.contains(name)) return "?";
  const Json& v = h[name];
  return v.is_string() ? v.get<std::string>() : v.dump().substr(0, 40);
}

}  // namespace

std::map<std::size_t, Json> read_checkpoint(const std::string& text, const std::string& path, const CheckpointKey& key,
                                            const std::function<void(const Json&)>& check, std::string* kept) {
  const std::string header = header_json(key).dump() + "\n";
  if (kept) *kept = header;
  std::map<std::size_t, Json> done;
  const std::size_t first_nl = text.find('\n');
  const Json h = Json::parse(text.substr(0, first_nl), nullptr, /*allow_exceptions=*/false);
  if (!h.is_object() || !h.contains("isd_checkpoint"))
    throw CheckpointMismatch("--checkpoint " + path + ": not an isd checkpoint (refusing to overwrite it)");
  const bool same = h["isd_checkpoint"] == Json(kFormatVersion) && h.contains("fingerprint") &&
                    h["fingerprint"] == Json(key.fingerprint) && h.contains("tasks") && h["tasks"] == Json(key.tasks);
  if (!same)
    throw CheckpointMismatch("--checkpoint " + path + " was written by a different command or inputs (" +
                             field_text(h, "fingerprint") + ", " + field_text(h, "tasks") + " " +
                             (h.contains("noun") && h["noun"].is_string() ? h["noun"].get<std::string>() : key.noun) +
                             "; this command: " + key.fingerprint + ", " + std::to_string(key.tasks) + " " + key.noun +
                             "): remove it or name another file");
  if (first_nl == std::string::npos) return done;
  std::size_t pos = first_nl + 1;
  for (std::size_t line_no = 2; pos < text.size(); ++line_no) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // torn by a kill: dropped
    const std::string l = text.substr(pos, nl - pos);
    pos = nl + 1;
    const auto refuse = [&](const std::string& why) {
      throw CheckpointMismatch("--checkpoint " + path + ":" + std::to_string(line_no) + ": " + why +
                               "; the file is damaged or was not written by isd: remove it or name another file");
    };
    const Json j = Json::parse(l, nullptr, false);
    if (j.is_discarded()) refuse("not a JSON line");
    if (!j.is_object() || j.size() != 2 || !j.contains("task") || !j.contains("result"))
      refuse("expected {\"task\":N,\"result\":…}");
    if (!j["task"].is_number_unsigned()) refuse("\"task\" is not a task number");
    const std::size_t i = j["task"].get<std::size_t>();
    if (i >= key.tasks)
      refuse("task " + std::to_string(i) + " does not exist (this command has " + std::to_string(key.tasks) + " " +
             key.noun + ")");
    const Json& result = j["result"];
    if (check) {
      try {
        check(result);
      } catch (const std::exception& e) {
        refuse("the result of task " + std::to_string(i) + " is not one isd writes (" + e.what() + ")");
      }
    }
    const auto [it, inserted] = done.emplace(i, result);
    if (!inserted) {
      if (it->second != result) refuse("task " + std::to_string(i) + " appears twice with different results");
      continue;
    }
    if (kept) *kept += l + "\n";
  }
  return done;
}

namespace detail {

Checkpoint::Checkpoint(const std::string& path, const CheckpointKey& key, const std::function<void(const Json&)>& check)
    : path_(path) {
  if (path.empty()) return;
  namespace fs = std::filesystem;
  support::check_replaceable_file(path);
  std::string kept = header_json(key).dump() + "\n";
  std::error_code ec;
  if (fs::exists(fs::symlink_status(path, ec)))
    done_ = read_checkpoint(support::read_input_file(path, kMaxCheckpointBytes), path, key, check, &kept);
  // Rewritten atomically (temporary + rename): the file on disk is always whole lines.
  support::write_file(path, kept);
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC | O_NOFOLLOW);
  if (fd_ < 0)
    throw std::runtime_error("--checkpoint " + path + ": cannot open for appending: " + std::strerror(errno));
}
Checkpoint::~Checkpoint() {
  if (fd_ >= 0) ::close(fd_);
}

void Checkpoint::record(std::size_t index, const Json& result) {
  if (fd_ < 0) return;
  Json line;
  line["task"] = index;
  line["result"] = result;
  const std::string text = line.dump() + "\n";
  // O_APPEND and one write of the whole line; retried only on a short write (then the line may be
  // torn by a kill, which the reader tolerates).
  std::size_t off = 0;
  while (off < text.size()) {
    const ssize_t w = ::write(fd_, text.data() + off, text.size() - off);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error("--checkpoint " + path_ + ": write failed: " + std::strerror(errno));
    }
    off += static_cast<std::size_t>(w);
  }
}

}  // namespace detail
}  // namespace isd::distrib
