// Output files and directories: mkstemp/mkdtemp beside the target, fsync, rename; bounded input.
#include "isd/support/files.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <mutex>
#include <set>
#include <streambuf>
#include <vector>

namespace fs = std::filesystem;

namespace isd::support {
namespace {

// Guards every rename into place and the registry of temporaries: the interrupt watcher takes it
// before removing temporaries, so it never sees half a swap.
std::mutex& commit_mutex() {
  static std::mutex m;
  return m;
}
std::set<std::string>& registry() {
  static std::set<std::string> r;
  return r;
}
void enroll(const std::string& p) {
  std::lock_guard<std::mutex> lock(commit_mutex());
  registry().insert(p);
}
void unenroll_locked(const std::string& p) { registry().erase(p); }
void unenroll(const std::string& p) {
  std::lock_guard<std::mutex> lock(commit_mutex());
  unenroll_locked(p);
}

std::string why() { return std::strerror(errno); }

// The process umask, read once (umask() can only be read by setting it).
mode_t process_umask() {
  static const mode_t mask = [] {
    const mode_t m = ::umask(022);
    ::umask(m);
    return m;
  }();
  return mask;
}
mode_t file_mode() { return static_cast<mode_t>(0666 & ~process_umask()); }

// Final directory and name of an output path ("out/" and "out/." name the directory "out").
fs::path normalised(const fs::path& p) {
  fs::path a = fs::absolute(p).lexically_normal();
  if (!a.has_filename()) a = a.parent_path();
  return a;
}

// "DIR/.NAME.isd-KIND.PID.XXXXXX": unique (mkstemp/mkdtemp), hidden, and recognisable as ours.
std::string temp_template(const fs::path& target, const char* kind) {
  return (target.parent_path() /
          ("." + target.filename().string() + ".isd-" + kind + "." + std::to_string(::getpid()) + ".XXXXXX"))
      .string();
}

void fsync_dir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    (void)::fsync(fd);
    ::close(fd);
  }
}

bool dir_is_empty(const fs::path& dir) {
  std::error_code ec;
  return fs::directory_iterator(dir, ec) == fs::directory_iterator() && !ec;
}

// A stream buffer on a file descriptor: 64 KiB buffered writes, errors remembered.
class FdBuf : public std::streambuf {
 public:
  explicit FdBuf(int fd) : fd_(fd), buf_(1u << 16) { setp(buf_.data(), buf_.data() + buf_.size()); }
  int error() const { return error_; }

 protected:
  int_type overflow(int_type ch) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  bool drain() {
    const char* p = pbase();
    while (p < pptr()) {
      const ssize_t n = ::write(fd_, p, static_cast<size_t>(pptr() - p));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        error_ = n < 0 ? errno : EIO;
        return false;
      }
      p += n;
    }
    setp(buf_.data(), buf_.data() + buf_.size());
    return true;
  }
  int fd_;
  std::vector<char> buf_;
  int error_ = 0;
};

}  // namespace

std::string read_input_file(const std::string& path, std::uintmax_t limit) {
  // O_NONBLOCK: opening a FIFO must not wait for a writer; a regular file ignores the flag.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw BadInputFile("cannot open '" + path + "': " + why());
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw BadInputFile("'" + path +
                       "' is not a regular file (isd reads only regular files, not devices, pipes or directories)");
  }
  auto too_large = [&] {
    return BadInputFile("'" + path + "' is larger than " + std::to_string(limit / (1024 * 1024)) +
                        " MiB, the limit for input files");
  };
  if (static_cast<std::uintmax_t>(st.st_size) > limit) {
    ::close(fd);
    throw too_large();
  }
  std::string text;
  char buf[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const std::string w = why();
      ::close(fd);
      throw BadInputFile("cannot read '" + path + "': " + w);
    }
    if (n == 0) break;
    text.append(buf, static_cast<size_t>(n));
    if (text.size() > limit) {  // the file grew while we read it
      ::close(fd);
      throw too_large();
    }
  }
  ::close(fd);
  return text;
}

void check_replaceable_file(const fs::path& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return;
    throw RefusedOutput("cannot write '" + path.string() + "': " + why());
  }
  if (!S_ISREG(st.st_mode))
    throw RefusedOutput("'" + path.string() + "' exists and is not a regular file (" +
                        (S_ISDIR(st.st_mode)   ? "a directory"
                         : S_ISLNK(st.st_mode) ? "a symbolic link"
                                               : "a device or pipe") +
                        "); isd replaces only regular files");
}

void check_replaceable_dir(const fs::path& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return;
    throw RefusedOutput("cannot use '" + path.string() + "': " + why());
  }
  if (S_ISLNK(st.st_mode)) throw RefusedOutput("'" + path.string() + "' is a symbolic link; isd does not replace it");
  if (!S_ISDIR(st.st_mode))
    throw RefusedOutput("'" + path.string() + "' exists and is not a directory; isd does not replace it");
  struct stat marker {};
  if (::lstat((path / kOutputMarker).c_str(), &marker) == 0 && S_ISREG(marker.st_mode)) return;
  if (dir_is_empty(path)) return;
  throw RefusedOutput(
      "'" + path.string() + "' exists and was not made by isd (it has no " + kOutputMarker +
      " file); isd replaces only its own output directories: choose a new directory or remove it yourself");
}

// ---- OutputFile -------------------------------------------------------------------------------

struct OutputFile::Impl {
  std::string path, tmp;
  int fd = -1;
  std::unique_ptr<FdBuf> buf;
  std::unique_ptr<std::ostream> os;
  bool done = false;
};

OutputFile::OutputFile(const std::string& path) : impl_(std::make_unique<Impl>()) {
  const fs::path target = normalised(path);
  if (!target.has_filename() || target == target.root_path()) throw RefusedOutput("'" + path + "' is not a file name");
  check_replaceable_file(target);
  remove_stale_temporaries(target.parent_path());
  std::string t = temp_template(target, "tmp");
  // mkstemp opens with O_CREAT|O_EXCL: a name somebody planted (a symlink) is never followed.
  const int fd = ::mkostemp(t.data(), O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("cannot write '" + path + "': " + why());
  (void)::fchmod(fd, file_mode());
  impl_->path = path;
  impl_->tmp = t;
  impl_->fd = fd;
  enroll(t);
  impl_->buf = std::make_unique<FdBuf>(fd);
  impl_->os = std::make_unique<std::ostream>(impl_->buf.get());
}

OutputFile::~OutputFile() {
  if (!impl_ || impl_->done) return;
  if (impl_->fd >= 0) ::close(impl_->fd);
  ::unlink(impl_->tmp.c_str());
  unenroll(impl_->tmp);
}

std::ostream& OutputFile::stream() { return *impl_->os; }
const std::string& OutputFile::temp_path() const { return impl_->tmp; }

void OutputFile::prepare() {
  Impl& I = *impl_;
  if (I.fd < 0) return;  // prepared already (or failed, which threw)
  auto fail = [&](const std::string& w) {
    if (I.fd >= 0) ::close(I.fd);
    I.fd = -1;
    ::unlink(I.tmp.c_str());
    unenroll(I.tmp);
    I.done = true;
    throw std::runtime_error("cannot write '" + I.path + "': " + w);
  };
  I.os->flush();
  if (!*I.os || I.buf->error() != 0) fail(std::strerror(I.buf->error() != 0 ? I.buf->error() : EIO));
  if (::fsync(I.fd) != 0) fail(why());
  const int rc = ::close(I.fd);
  I.fd = -1;
  if (rc != 0) fail(why());
}

void OutputFile::commit() {
  Impl& I = *impl_;
  if (I.done) throw std::runtime_error("cannot write '" + I.path + "': written already or failed");
  prepare();
  const fs::path target = normalised(I.path);
  try {
    check_replaceable_file(target);  // again: the target may have changed while we wrote
  } catch (...) {
    ::unlink(I.tmp.c_str());
    unenroll(I.tmp);
    I.done = true;
    throw;
  }
  {
    std::lock_guard<std::mutex> lock(commit_mutex());
    if (::rename(I.tmp.c_str(), target.c_str()) != 0) {
      const std::string w = why();
      ::unlink(I.tmp.c_str());
      unenroll_locked(I.tmp);
      I.done = true;
      throw std::runtime_error("cannot write '" + I.path + "': " + w);
    }
    unenroll_locked(I.tmp);
  }
  I.done = true;
  fsync_dir(target.parent_path());
}

void write_file(const std::string& path, const std::string& text) {
  OutputFile f(path);
  f.stream() << text;
  f.commit();
}

namespace {

// A second name for `target` beside it (a hard link, ".NAME.isd-old.PID.N"), so that it can be put
// back after it was replaced; "" when it does not exist or cannot be linked.
std::string keep_old(const fs::path& target) {
  struct stat st {};
  if (::lstat(target.c_str(), &st) != 0) return "";
  static std::atomic<unsigned> counter{0};
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::string name = temp_template(target, "old");
    name.replace(name.size() - 6, 6, std::to_string(100000 + counter.fetch_add(1) % 900000));
    if (::link(target.c_str(), name.c_str()) == 0) {
      enroll(name);
      return name;
    }
    if (errno != EEXIST) break;
  }
  throw std::runtime_error("cannot keep the old '" + target.string() + "' while replacing it: " + why());
}

}  // namespace

void write_files(const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<std::unique_ptr<OutputFile>> outs;
  for (const auto& [path, text] : files) {
    outs.push_back(std::make_unique<OutputFile>(path));
    outs.back()->stream() << text;
  }
  for (auto& o : outs) o->prepare();  // every byte on disk before anything is renamed
  // Renames only from here; each replaced file keeps a second name until all are in place.
  std::vector<std::pair<fs::path, std::string>> done;  // target, its old version ("" if none)
  const auto forget = [&](const std::string& old) {
    if (old.empty()) return;
    ::unlink(old.c_str());
    unenroll(old);
  };
  try {
    for (size_t i = 0; i < outs.size(); ++i) {
      const fs::path target = normalised(files[i].first);
      const std::string old = keep_old(target);
      try {
        outs[i]->commit();
      } catch (...) {
        forget(old);
        throw;
      }
      done.emplace_back(target, old);
    }
  } catch (...) {
    for (auto it = done.rbegin(); it != done.rend(); ++it) {
      if (it->second.empty()) {
        ::unlink(it->first.c_str());
      } else if (::rename(it->second.c_str(), it->first.c_str()) == 0) {
        unenroll(it->second);
      }
    }
    throw;
  }
  for (const auto& d : done) forget(d.second);
}

// ---- OutputDir --------------------------------------------------------------------------------

OutputDir::OutputDir(const fs::path& final_dir) : final_(normalised(final_dir)) {
  if (final_ == final_.root_path()) throw RefusedOutput("isd does not replace the root directory");
  check_replaceable_dir(final_);
  const fs::path parent = final_.parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw std::runtime_error("cannot create '" + parent.string() + "': " + ec.message());
  remove_stale_temporaries(parent);
  std::string t = temp_template(final_, "tmp");
  if (::mkdtemp(t.data()) == nullptr)
    throw std::runtime_error("cannot create a directory in '" + parent.string() + "': " + why());
  tmp_ = t;
  enroll(t);
  (void)::chmod(tmp_.c_str(), static_cast<mode_t>(0777 & ~process_umask()));
  write_file((tmp_ / kOutputMarker).string(), "made by isd; isd may replace this directory as a whole\n");
}

OutputDir::~OutputDir() {
  if (done_) return;
  std::error_code ec;
  fs::remove_all(tmp_, ec);
  unenroll(tmp_.string());
}

void OutputDir::commit() {
  check_replaceable_dir(final_);
  fs::path old;
  {
    std::lock_guard<std::mutex> lock(commit_mutex());
    struct stat st {};
    if (::lstat(final_.c_str(), &st) == 0 && !dir_is_empty(final_)) {
      // Move the old output aside onto a fresh empty directory (rename replaces an empty one).
      std::string o = temp_template(final_, "old");
      if (::mkdtemp(o.data()) == nullptr)
        throw std::runtime_error("cannot replace '" + final_.string() + "': " + why());
      if (::rename(final_.c_str(), o.c_str()) != 0) {
        const std::string w = why();
        ::rmdir(o.c_str());
        throw std::runtime_error("cannot replace '" + final_.string() + "': " + w);
      }
      old = o;
    }
    if (::rename(tmp_.c_str(), final_.c_str()) != 0) {
      const std::string w = why();
      if (!old.empty()) (void)::rename(old.c_str(), final_.c_str());  // put the old output back
      throw std::runtime_error("cannot rename the output into '" + final_.string() + "': " + w);
    }
    unenroll_locked(tmp_.string());
    done_ = true;
  }
  fsync_dir(final_.parent_path());
  if (!old.empty()) {
    std::error_code ec;
    fs::remove_all(old, ec);
  }
}

// ---- leftovers --------------------------------------------------------------------------------

namespace {

// The PID in a temporary's name, or 0 when the name is not one of isd's: ".NAME.isd-tmp.PID.XXXXXX"
// and ".NAME.isd-old.PID.XXXXXX" (this version), ".NAME.tmp-PID" (reproduce's, older versions).
long temp_pid(const std::string& name) {
  auto digits = [](const std::string& s) {
    if (s.empty() || s.size() > 10 || s.find_first_not_of("0123456789") != std::string::npos) return 0L;
    return std::stol(s);
  };
  if (name.size() < 2 || name[0] != '.') return 0;
  for (const char* kind : {".isd-tmp.", ".isd-old."}) {
    const auto k = name.rfind(kind);
    if (k == std::string::npos || k == 0) continue;
    const auto start = k + std::strlen(kind);
    const auto dot = name.find('.', start);
    if (dot == std::string::npos || name.size() - dot < 7) continue;  // ".XXXXXX" (and a suffix)
    return digits(name.substr(start, dot - start));
  }
  const auto k = name.rfind(".tmp-");
  if (k != std::string::npos && k > 0) return digits(name.substr(k + 5));
  return 0;
}

}  // namespace

void remove_stale_temporaries(const fs::path& dir) {
  std::error_code ec;
  const std::time_t now = std::time(nullptr);
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const long pid = temp_pid(name);
    if (pid <= 0) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM) continue;  // still running
    struct stat st {};
    if (::lstat(it->path().c_str(), &st) != 0 || S_ISLNK(st.st_mode)) continue;
    // In a shared folder (/tmp, mode 1777) only the effective user's own leftovers are ours to
    // remove, root's isd included: another user's may belong to a process in another PID namespace.
    if (st.st_uid != ::geteuid()) continue;
    if (now - st.st_mtime < kStaleSeconds) continue;
    std::error_code rm;
    fs::remove_all(it->path(), rm);
  }
}

void remove_registered_temporaries() noexcept {
  std::lock_guard<std::mutex> lock(commit_mutex());
  for (const auto& p : registry()) {
    // Other threads may still be writing into a directory: rename it first, so that files they
    // create by path afterwards fail instead of landing in a half-removed directory.
    std::string q = p;
    struct stat st {};
    if (::lstat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode) && ::rename(p.c_str(), (p + "-removing").c_str()) == 0)
      q = p + "-removing";
    std::error_code ec;
    for (int attempt = 0; attempt < 3 && fs::symlink_status(q, ec).type() != fs::file_type::not_found; ++attempt)
      fs::remove_all(q, ec);
  }
  registry().clear();
}

}  // namespace isd::support
