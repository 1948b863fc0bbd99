// The run-time C++ compiler: resolution on trusted ground and the identity probe (compiler.h).
//
// A compiler taken from anywhere on PATH would run as whoever runs isd — as root, a world-writable
// folder first on PATH (or an empty entry while the working directory is such a folder) would give
// its `c++` root's rights. So the program is found once, in absolute PATH entries only, and run only
// when everything that decides what runs belongs to root or the user and no one else can write it:
// the rule the model cache already applies to its own directory and files (cache.h).
#include "compiler.h"

#include "cache.h"
#include "isd/codegen/loader.h"
#include "process.h"

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>

namespace isd::codegen::detail {
namespace fs = std::filesystem;

namespace {

/// Checks one absolute path, component by component from '/', following each symbolic link (whose
/// own owner is checked, and then its target's path). Iterative: a work-list of paths still to walk.
std::string walk(const std::string& path) {
  std::vector<fs::path> todo{fs::path(path).lexically_normal()};
  int links = 0;
  while (!todo.empty()) {
    const fs::path p = todo.back();
    todo.pop_back();
    fs::path prefix = "/";
    std::vector<fs::path> parts(p.begin(), p.end());
    for (std::size_t i = 0; i < parts.size(); ++i) {
      if (i > 0) prefix /= parts[i];
      const bool last = i + 1 == parts.size();
      struct stat st {};
      if (::lstat(prefix.c_str(), &st) != 0) return prefix.string() + ": " + std::strerror(errno);
      const std::string owner = untrusted_stat_reason(st, true, false);
      if (!owner.empty()) return prefix.string() + ": " + owner;
      if (S_ISLNK(st.st_mode)) {
        if (++links > 40) return prefix.string() + ": too many levels of symbolic links";
        char buf[PATH_MAX];
        const ssize_t n = ::readlink(prefix.c_str(), buf, sizeof buf - 1);
        if (n < 0) return prefix.string() + ": " + std::strerror(errno);
        fs::path target(std::string(buf, static_cast<std::size_t>(n)));
        if (target.is_relative()) target = prefix.parent_path() / target;
        for (std::size_t k = i + 1; k < parts.size(); ++k) target /= parts[k];
        todo.push_back(target.lexically_normal());
        break;  // the rest of this path is walked through the target
      }
      const bool sticky_dir = S_ISDIR(st.st_mode) && (st.st_mode & S_ISVTX) != 0 && !last;
      if (!sticky_dir) {
        const std::string mode = untrusted_stat_reason(st, true, true);
        if (!mode.empty()) return prefix.string() + ": " + mode;
      }
      if (last && !S_ISREG(st.st_mode)) return prefix.string() + ": not a regular file";
      if (last && (st.st_mode & S_IXUSR) == 0) return prefix.string() + ": not executable";
      if (!last && !S_ISDIR(st.st_mode)) return prefix.string() + ": not a directory";
    }
  }
  return "";
}

/// `word` as an absolute path: as given when it names a path (relative ones from the working
/// directory, as the user wrote them), else the first executable in an absolute PATH entry.
std::string locate(const std::string& word, const std::string& reported_as) {
  if (word.find('/') != std::string::npos) {
    const fs::path p = fs::path(word).is_absolute() ? fs::path(word) : fs::current_path() / word;
    if (::access(p.c_str(), X_OK) != 0)
      throw std::runtime_error("cannot run the C++ compiler '" + reported_as + "': " + p.string() + ": " +
                               std::strerror(errno) + " (set ISD_CXX to a working compiler)");
    return p.lexically_normal().string();
  }
  const char* env = std::getenv("PATH");
  const std::string path = env ? env : "/usr/local/bin:/usr/bin:/bin";
  std::size_t start = 0;
  for (;;) {
    const std::size_t colon = path.find(':', start);
    const std::string dir = path.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    // An empty entry, '.', or any relative one would be the working directory (or below it).
    if (!dir.empty() && dir[0] == '/') {
      const fs::path p = fs::path(dir) / word;
      struct stat st {};
      if (::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(p.c_str(), X_OK) == 0)
        return p.lexically_normal().string();
    }
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  throw std::runtime_error("cannot run the C++ compiler '" + reported_as + "': no executable '" + word +
                           "' in the absolute entries of PATH: No such file or directory (empty and relative "
                           "entries are skipped; set ISD_CXX to a working compiler)");
}

std::string fingerprint_of(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return path + " ?\n";
  return path + " " + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino) + " " + std::to_string(st.st_size) +
         " " + std::to_string(st.st_mtim.tv_sec) + "." + std::to_string(st.st_mtim.tv_nsec) + " " +
         std::to_string(st.st_ctim.tv_sec) + "." + std::to_string(st.st_ctim.tv_nsec) + "\n";
}

bool is_launcher(const std::string& program) {
  const std::string base = fs::path(program).filename().string();
  return base == "ccache" || base == "sccache" || base == "distcc";
}

/// This CPU as -march=native sees it: the model name and flags of /proc/cpuinfo; "" when unknown
/// (then the probe is not kept on disk: a cache shared by machines must not mix their CPUs).
std::string cpu_identity() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model, flags;
  while (std::getline(in, line) && (model.empty() || flags.empty())) {
    if (model.empty() && line.rfind("model name", 0) == 0) model = line;
    if (flags.empty() && (line.rfind("flags", 0) == 0 || line.rfind("Features", 0) == 0)) flags = line;
  }
  return flags.empty() ? "" : model + "\n" + flags + "\n";
}

}  // namespace

std::string untrusted_program_reason(const std::string& path) { return walk(path); }

std::string compiler_command(const LoadOptions& options) {
  if (!options.compiler.empty()) return options.compiler;
  if (const char* e = std::getenv("ISD_CXX"); e != nullptr && *e != '\0') return e;
  return "c++";
}

Compiler resolve_compiler(const std::string& command) {
  static std::mutex m;
  static std::map<std::pair<std::string, std::string>, Compiler> known;
  const char* path_env = std::getenv("PATH");
  const auto key = std::make_pair(command, std::string(path_env ? path_env : ""));
  {
    const std::lock_guard<std::mutex> lock(m);
    if (auto it = known.find(key); it != known.end()) return it->second;
  }
  Compiler c;
  c.reported_as = command;
  c.argv = split_words(command);
  if (c.argv.empty()) throw std::runtime_error("the C++ compiler command '" + command + "' is blank");
  const std::size_t programs = is_launcher(c.argv[0]) && c.argv.size() > 1 ? 2 : 1;
  for (std::size_t i = 0; i < programs; ++i) {
    c.argv[i] = locate(c.argv[i], command);
    if (const std::string bad = untrusted_program_reason(c.argv[i]); !bad.empty())
      throw std::runtime_error("refusing to run the C++ compiler '" + command + "' (" + c.argv[i] + "): " + bad +
                               "; only a compiler that root or you alone can change is run (set ISD_CXX to one, "
                               "e.g. ISD_CXX=/usr/bin/c++)");
    c.fingerprint += fingerprint_of(c.argv[i]);
  }
  const std::lock_guard<std::mutex> lock(m);
  return known.emplace(key, c).first->second;
}

std::string compiler_identity(const Compiler& compiler, const std::string& cache_dir) {
  static std::mutex m;
  static std::map<std::string, std::string> known;  // by fingerprint, command and flags
  std::vector<std::string> argv = compiler.argv;
  for (const auto& f : compile_flags())
    if (f != "-shared") argv.push_back(f);
  std::string key = compiler.fingerprint;
  for (const auto& a : argv) key += a + "\n";
  {
    const std::lock_guard<std::mutex> lock(m);
    if (auto it = known.find(key); it != known.end()) return it->second;
  }
  // Kept on disk under the compiler's fingerprint, the flags and the CPU: a later process that finds
  // it does not run the compiler at all.
  const std::string cpu = cpu_identity();
  fs::path kept;
  if (!cache_dir.empty() && !cpu.empty() && untrusted_dir_reason(cache_dir).empty()) {
    kept = fs::path(cache_dir) / ("compiler-" + sha256_hex(key + cpu).substr(0, 32) + ".id");
    std::string why;
    if (std::optional<std::string> id = read_trusted(kept.string(), 1u << 20, true, why)) {
      const std::lock_guard<std::mutex> lock(m);
      return known.emplace(key, *id).first->second;
    }
  }
  for (const char* a : {"-dM", "-E", "-x", "c++", "/dev/null"}) argv.emplace_back(a);
  const ProcessResult r = run_process(argv);
  // A compiler that cannot run gets no entry: the compile itself reports it.
  if (!r.started) return "";
  const std::string id = "exit " + std::to_string(r.exit_code) + "\n" + r.output;
  if (!kept.empty() && r.exit_code == 0) {
    try {
      write_private_atomic(kept.string(), id);
    } catch (const std::exception&) {
      // Only a saving lost: the next process probes again.
    }
  }
  const std::lock_guard<std::mutex> lock(m);
  return known.emplace(key, id).first->second;
}

}  // namespace isd::codegen::detail
