// run_tasks(): dynamic hand-out of task indices from rank 0, results gathered in index order.
//
// Protocol (MPI_COMM_WORLD, point to point only): a worker rank sends a message on kTagResult
// holding the index of the task it finished (or kNone at start) followed by the result's JSON text,
// or on kTagError the failure's text; rank 0 answers each with the next index to run, kNone to
// stop. Rank 0's main thread only talks MPI (MPI_THREAD_FUNNELED) and polls without blocking, since
// Open MPI's blocking receive spins a core that rank 0's own worker thread needs.
#include "isd/distrib/tasks.h"

#include "checkpoint.h"

#include "isd/support/interrupt.h"

#ifdef ISD_WITH_MPI
// The C API only: the deprecated C++ bindings' header does not compile cleanly with -Wextra.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

namespace isd::distrib {
namespace {

int g_rank = 0, g_size = 1;
#ifdef ISD_WITH_MPI
bool g_mpi = false;  // MPI_Init ran (under a launcher only)
#endif

using Clock = std::chrono::steady_clock;

// Testing hook (docs/scale-out.md): ISD_DISTRIB_STOP_AFTER=K ends the process abruptly (as a kill
// would) once K tasks have been recorded in this run, to test resuming from a checkpoint.
std::optional<std::size_t> stop_after() {
  const char* v = std::getenv("ISD_DISTRIB_STOP_AFTER");
  if (v == nullptr || *v == '\0') return std::nullopt;
  return static_cast<std::size_t>(std::strtoull(v, nullptr, 10));
}

std::string format_seconds(double s) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(s < 10 ? 1 : 0);
  if (s < 120)
    o << s << " s";
  else if (s < 7200)
    o << s / 60 << " min";
  else
    o << s / 3600 << " h";
  return o.str();
}

/// Rank 0's bookkeeping: results by index, checkpoint lines, progress lines.
class Collector {
 public:
  Collector(std::size_t n, const RunOptions& o)
      : n_(n),
        o_(o),
        results_(n),
        checkpoint_(o.checkpoint, CheckpointKey{fingerprint_hash(o.fingerprint), n, o.noun}, o.check_result),
        stop_after_(stop_after()) {
    for (auto& [i, r] : checkpoint_.done()) results_[i] = std::move(r);
    resumed_ = checkpoint_.done().size();
    done_ = resumed_;
    for (std::size_t i = 0; i < n; ++i)
      if (!checkpoint_.done().count(i)) pending_.push_back(i);
    checkpoint_.done().clear();
    if (resumed_ > 0 && o.progress)
      std::cerr << "isd: resuming from " << o.checkpoint << ": " << resumed_ << '/' << n << ' ' << o.noun
                << " already done\n";
  }
  std::optional<std::size_t> next() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (o_.keep_on_interrupt && support::interrupt_received() && !failed_) failed_ = "Sinterrupted";
    if (failed_ || pending_.empty()) return std::nullopt;
    const std::size_t i = pending_.front();
    pending_.pop_front();
    return i;
  }
  void finished(std::size_t i, Json result) {
    std::lock_guard<std::mutex> lock(mutex_);
    checkpoint_.record(i, result);
    results_[i] = std::move(result);
    ++done_;
    if (stop_after_ && done_ - resumed_ >= *stop_after_) {
      std::cerr << "isd: ISD_DISTRIB_STOP_AFTER reached, ending abruptly\n" << std::flush;
      std::_Exit(3);
    }
    progress(false);
  }
  /// `why` starts with its kind: 'I' bad input (std::invalid_argument, exit 2), 'S' interrupted,
  /// 'E' any other failure; the rest is the message.
  void fail(const std::string& why) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!failed_) failed_ = why.empty() ? std::string("Eunknown failure") : why;
  }
  bool complete() {
    std::lock_guard<std::mutex> lock(mutex_);
    return done_ == n_;
  }
  std::vector<Json> take() {
    progress(true);
    if (failed_) {
      const std::string text = failed_->substr(1);
      if ((*failed_)[0] == 'S' && o_.keep_on_interrupt) return std::move(results_);  // null where unfinished
      if ((*failed_)[0] == 'S') throw support::Interrupted();                        // Ctrl-C: exit 130, as without MPI
      if ((*failed_)[0] == 'I') throw std::invalid_argument(text);  // bad input: exit 2, as without MPI
      throw TaskFailed(text);
    }
    return std::move(results_);
  }

 private:
  void progress(bool last) {
    if (!o_.progress) return;
    const auto now = Clock::now();
    if (!last && now - last_line_ < std::chrono::seconds(1)) return;
    // The closing line only after a run long enough to have shown progress: a quick sweep's
    // stderr stays as it was before scale-out.
    if (last && (done_ == resumed_ || now - start_ < std::chrono::seconds(1))) return;
    last_line_ = now;
    const double s = std::chrono::duration<double>(now - start_).count();
    const std::size_t ran = done_ - resumed_;
    std::ostringstream line;
    line << "isd: " << done_ << '/' << n_ << ' ' << o_.noun;
    if (s > 0 && ran > 0) {
      const double rate = ran / s;
      line.precision(3);
      line << ", " << rate << "/s";
      if (done_ < n_)
        line << ", about " << format_seconds((n_ - done_) / rate) << " left";
      else
        line << ", " << format_seconds(s);
    }
    if (g_size > 1) line << " (" << g_size << " ranks)";
    std::cerr << line.str() << '\n';
  }

  std::size_t n_;
  const RunOptions& o_;
  std::vector<Json> results_;
  detail::Checkpoint checkpoint_;
  std::optional<std::size_t> stop_after_;
  std::deque<std::size_t> pending_;
  std::size_t resumed_ = 0, done_ = 0;
  std::optional<std::string> failed_;
  std::mutex mutex_;
  Clock::time_point start_ = Clock::now(), last_line_ = Clock::now();
};

// A task's exception as text, its kind first (Collector::fail); bad input keeps its own message.
std::string task_error(std::size_t i, const std::exception& e) {
  if (dynamic_cast<const support::Interrupted*>(&e)) return "Sinterrupted";
  if (dynamic_cast<const std::invalid_argument*>(&e)) return std::string("I") + e.what();
  if (dynamic_cast<const TaskFailed*>(&e)) return std::string("E") + e.what();  // already names its task
  return "Etask " + std::to_string(i) + ": " + e.what();
}

// Task i in a forked child: the child starts from this process's state as it is now, which is the
// same before every task (the parent runs no task itself) and on every rank.
Json run_isolated(const Task& task, std::size_t i) {
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  std::cout.flush();
  std::cerr.flush();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]), ::close(fds[1]);
    throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::close(fds[0]);
    std::string out;
    try {
      out = "R" + task(i).dump();
    } catch (const std::exception& e) {
      out = task_error(i, e);
    } catch (...) {
      out = "Eunknown exception";
    }
    std::size_t off = 0;
    while (off < out.size()) {
      const ssize_t w = ::write(fds[1], out.data() + off, out.size() - off);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) break;
      off += static_cast<std::size_t>(w);
    }
    ::_exit(0);  // no atexit handlers, no MPI_Finalize: the child is not an MPI process
  }
  ::close(fds[1]);
  std::string in;
  char buf[65536];
  for (;;) {
    const ssize_t r = ::read(fds[0], buf, sizeof buf);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    in.append(buf, static_cast<std::size_t>(r));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (in.empty() || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(WIFSIGNALED(status)
                                 ? "the task's process ended by signal " + std::to_string(WTERMSIG(status))
                                 : std::string("the task's process ended without a result"));
  if (in[0] == 'S') throw support::Interrupted();
  if (in[0] == 'I') throw std::invalid_argument(in.substr(1));
  if (in[0] == 'E') throw TaskFailed(in.substr(1));
  return Json::parse(in.begin() + 1, in.end());
}

Json run_one(const Task& task, std::size_t i, bool isolate) { return isolate ? run_isolated(task, i) : task(i); }

// Runs tasks from the collector on this thread until none is left or one fails.
void work_locally(Collector& c, const Task& task, bool isolate) {
  while (auto i = c.next()) {
    try {
      support::throw_if_abandoned();  // Ctrl-C in Python (interrupt.h): no further task
      c.finished(*i, run_one(task, *i, isolate));
    } catch (const std::exception& e) {
      c.fail(task_error(*i, e));
    }
  }
}

#ifdef ISD_WITH_MPI
constexpr int kTagResult = 1, kTagError = 2, kTagIndex = 3;
constexpr std::int64_t kNone = -1;

// Rank 0 builds the collector (reads the checkpoint); every rank learns whether that worked, so a
// refused checkpoint ends every rank with the same error.
void open_everywhere(std::size_t n, const RunOptions& o, std::optional<Collector>& c) {
  std::string error;
  int kind = 0;  // 0 ok, 1 mismatch (exit 2), 2 other failure
  if (g_rank == 0) {
    try {
      c.emplace(n, o);
    } catch (const CheckpointMismatch& e) {
      kind = 1, error = e.what();
    } catch (const std::invalid_argument& e) {
      kind = 1, error = e.what();
    } catch (const std::exception& e) {
      kind = 2, error = e.what();
    }
  }
  int len = static_cast<int>(error.size());
  MPI_Bcast(&kind, 1, MPI_INT, 0, MPI_COMM_WORLD);
  MPI_Bcast(&len, 1, MPI_INT, 0, MPI_COMM_WORLD);
  error.resize(static_cast<std::size_t>(len));
  if (len > 0) MPI_Bcast(error.data(), len, MPI_CHAR, 0, MPI_COMM_WORLD);
  if (kind == 1) throw CheckpointMismatch(error);
  if (kind == 2) throw std::runtime_error(error);
}

std::vector<Json> run_root(Collector& c, const Task& task, bool isolate) {
  std::thread local([&] { work_locally(c, task, isolate); });
  int stopped = 0;
  std::vector<char> buffer;
  while (stopped < g_size - 1) {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (!flag) {
      std::this_thread::sleep_for(std::chrono::microseconds(100));
      continue;
    }
    int count = 0;
    MPI_Get_count(&st, MPI_CHAR, &count);
    buffer.resize(static_cast<std::size_t>(count));
    MPI_Recv(buffer.data(), count, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (st.MPI_TAG == kTagError) {
      c.fail(std::string(buffer.begin(), buffer.end()));
    } else {
      std::int64_t done = kNone;
      std::memcpy(&done, buffer.data(), sizeof done);
      if (done != kNone) {
        const Json result = Json::parse(buffer.begin() + sizeof done, buffer.end());
        c.finished(static_cast<std::size_t>(done), result);
      }
    }
    const std::optional<std::size_t> next = c.next();
    const std::int64_t reply = next ? static_cast<std::int64_t>(*next) : kNone;
    MPI_Send(&reply, 1, MPI_INT64_T, st.MPI_SOURCE, kTagIndex, MPI_COMM_WORLD);
    if (!next) ++stopped;
  }
  local.join();
  return c.take();
}

void run_worker(const Task& task, bool isolate) {
  std::string message(sizeof(std::int64_t), '\0');
  std::int64_t none = kNone;
  std::memcpy(message.data(), &none, sizeof none);
  int tag = kTagResult;
  for (;;) {
    MPI_Send(message.data(), static_cast<int>(message.size()), MPI_CHAR, 0, tag, MPI_COMM_WORLD);
    std::int64_t i = kNone;
    MPI_Recv(&i, 1, MPI_INT64_T, 0, kTagIndex, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (i == kNone) return;
    try {
      const std::string text = run_one(task, static_cast<std::size_t>(i), isolate).dump();
      message.assign(sizeof i, '\0');
      std::memcpy(message.data(), &i, sizeof i);
      message += text;
      tag = kTagResult;
    } catch (const std::exception& e) {
      message = task_error(static_cast<std::size_t>(i), e);
      tag = kTagError;
    }
  }
}
#endif

}  // namespace

Session::Session(int* argc, char*** argv) {
#ifdef ISD_WITH_MPI
  // Only under a launcher: a plain `isd …` must not pay for (or depend on) an MPI singleton start.
  const bool launched = std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMIX_RANK") || std::getenv("PMI_RANK") ||
                        std::getenv("PMI_SIZE");
  if (!launched) return;
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  g_mpi = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
#else
  (void)argc, (void)argv;
#endif
}

Session::~Session() {
#ifdef ISD_WITH_MPI
  if (g_mpi) MPI_Finalize();
#endif
}

int rank() { return g_rank; }
int size() { return g_size; }
bool is_root() { return g_rank == 0; }
bool built_with_mpi() {
#ifdef ISD_WITH_MPI
  return true;
#else
  return false;
#endif
}

std::vector<Json> run_tasks(std::size_t n, const Task& task, const RunOptions& options) {
#ifdef ISD_WITH_MPI
  if (g_size > 1) {
    std::optional<Collector> c;
    open_everywhere(n, options, c);
    if (g_rank == 0) return run_root(*c, task, options.isolate);
    run_worker(task, options.isolate);
    return {};
  }
#endif
  Collector c(n, options);
  work_locally(c, task, options.isolate);
  return c.take();
}

std::string fingerprint_hash(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char ch : text) h = (h ^ ch) * 1099511628211ull;
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

Json encode_double(double x) {
  if (std::isfinite(x)) return x;
  if (std::isnan(x)) return "nan";
  return x > 0 ? "inf" : "-inf";
}

double decode_double(const Json& j) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const std::string& s = j.get_ref<const std::string&>();
    if (s == "inf") return INFINITY;
    if (s == "-inf") return -INFINITY;
    if (s == "nan") return NAN;
  }
  throw std::invalid_argument("not a number: " + j.dump().substr(0, 40));
}

}  // namespace isd::distrib
