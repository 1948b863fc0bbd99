// isd/support/files.h — every file and directory isd writes goes through here.
//
// Promises (docs/files.md):
//   * an output is written to a temporary created with mkstemp/mkdtemp in the target's own
//     directory (O_EXCL, so a planted symlink is never followed), fsync'ed, then renamed into place:
//     readers see the old output or the complete new one, never a partial file;
//   * an existing target is replaced only if isd could have made it: a regular file for a file, a
//     directory that is empty or holds the marker file `.isd-output` for a directory; anything
//     else (a symlink, a device, a folder of the user's, `.`, `~`) is refused with RefusedOutput;
//   * temporaries are registered while they exist, so a signal handler can remove them
//     (interrupt.h), and stale ones of dead processes are removed at the next start;
//   * input files must be regular files of at most kMaxInputBytes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace isd::support {

/// Bad input or an output isd must not touch: the CLI maps it to exit status 2.
class RefusedOutput : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};
class BadInputFile : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Largest input file isd reads (network files, scripts): 16 MiB.
inline constexpr std::uintmax_t kMaxInputBytes = 16u * 1024u * 1024u;
/// The file inside every output directory isd makes; only such directories are ever replaced.
inline constexpr const char* kOutputMarker = ".isd-output";
/// Temporaries of processes that are gone and older than this are removed at start (seconds).
inline constexpr int kStaleSeconds = 3600;

/// The whole of a regular file of at most `limit` bytes. Throws BadInputFile (not found, not a
/// regular file — /dev/zero, a FIFO, a directory — or too large) with a message naming `path`.
std::string read_input_file(const std::string& path, std::uintmax_t limit = kMaxInputBytes);

/// Throws RefusedOutput unless `path` is missing or a regular file (not a symlink).
void check_replaceable_file(const std::filesystem::path& path);
/// Throws RefusedOutput unless `path` is missing, an empty directory, or a directory holding
/// kOutputMarker (not a symlink).
void check_replaceable_dir(const std::filesystem::path& path);

/// An output file being written. The data goes to a fresh temporary beside `path`; commit()
/// fsyncs it and renames it over `path`. Destroyed without commit() (an exception, an early return)
/// it removes the temporary: nothing partial is left behind.
class OutputFile {
 public:
  explicit OutputFile(const std::string& path);  ///< throws RefusedOutput / std::runtime_error
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  std::ostream& stream();
  /// commit()'s first half: flushes, fsyncs and closes the temporary, so that what remains is a
  /// rename. Throws std::runtime_error (disk full, …) and removes the temporary on failure.
  void prepare();
  void commit();  ///< prepare() when not done yet, then the rename; throws std::runtime_error, the temporary removed
  const std::string& temp_path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// `text` into `path` through an OutputFile.
void write_file(const std::string& path, const std::string& text);

/// Several files as one unit (a header and its source): every temporary is written and fsync'ed
/// (OutputFile::prepare) before the first rename, and when a rename fails the files already renamed
/// are put back as they were (an old version restored, a new file removed). So a full disk or a
/// refused target leaves every target as it was; readers may see some files new and some old only
/// during the renames themselves. Missing parent directories must exist already.
void write_files(const std::vector<std::pair<std::string, std::string>>& files);

/// An output directory being built: a fresh directory (mkdtemp) beside `final_dir` holding
/// kOutputMarker; commit() swaps it into place (the old output survives until the new one is
/// complete). Destroyed without commit() it is removed. Refuses (RefusedOutput) at construction and
/// again at commit() when `final_dir` is not replaceable (check_replaceable_dir).
class OutputDir {
 public:
  explicit OutputDir(const std::filesystem::path& final_dir);
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;
  const std::filesystem::path& path() const { return tmp_; }
  const std::filesystem::path& final_path() const { return final_; }
  void commit();

 private:
  std::filesystem::path final_, tmp_;
  bool done_ = false;
};

/// Removes temporaries isd left in `dir` (names `.NAME.isd-tmp.PID.XXXXXX`) whose process PID no
/// longer runs, that are older than kStaleSeconds and that belong to the effective user (in a
/// shared folder, root's isd leaves other users' files alone). Errors are ignored (best effort).
void remove_stale_temporaries(const std::filesystem::path& dir);

/// Removes every temporary still registered (files and directories); used on a signal, from the
/// interrupt watcher thread. Holds the commit lock, so no rename is half done.
void remove_registered_temporaries() noexcept;

}  // namespace isd::support
