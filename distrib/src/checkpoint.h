// The checkpoint file of run_tasks() (docs/scale-out.md "Checkpoint format"), rank 0 only.
#pragma once

#include "isd/distrib/tasks.h"

#include <cstddef>
#include <functional>
#include <map>
#include <string>

namespace isd::distrib::detail {

class Checkpoint {
 public:
  /// No file when `path` is empty. Otherwise reads an existing file (refusing one whose header does
  /// not match or that has a damaged or forged line: CheckpointMismatch), rewrites it atomically without a torn last
  /// line, and keeps it open for appending; a missing file is created with its header. Every line read is checked by
  /// read_checkpoint() (with `check` on each result).
  Checkpoint(const std::string& path, const CheckpointKey& key, const std::function<void(const Json&)>& check);
  ~Checkpoint();
  Checkpoint(const Checkpoint&) = delete;
  Checkpoint& operator=(const Checkpoint&) = delete;

  std::map<std::size_t, Json>& done() { return done_; }
  /// Appends the line of one finished task (one write(2) of a whole line, so a kill leaves at most
  /// a torn last line, which the next run drops).
  void record(std::size_t index, const Json& result);

 private:
  std::string path_;
  int fd_ = -1;
  std::map<std::size_t, Json> done_;
};

}  // namespace isd::distrib::detail
