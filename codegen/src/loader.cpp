// The run-time loader: built-in table, or compile → cache → dlopen (see isd/codegen/loader.h).
#include "isd/codegen/loader.h"
#include "isd/codegen/emit_network.h"
#include "isd/codegen/interpreted.h"
#include "isd/synth/derive_linear.h"
#include "isd/synth/compose.h"
#include "isd/synth/progress.h"
#include "emission_cache.h"

#include "isd/generated/registry.h"
#include "cache.h"
#include "compiler.h"
#include "isd/support/interrupt.h"
#include "process.h"

#include <cctype>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <dlfcn.h>
#include <filesystem>
#include <csignal>
#include <thread>
#include <condition_variable>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <system_error>

namespace isd::codegen {
namespace detail {
extern const char* const kModelHeaderText;
}

namespace fs = std::filesystem;

namespace {

// Bumped whenever the cache's layout or rules change, so that no object of an older layout is reused.
constexpr const char* kCacheFormat = "isd model cache 2 (sha256 sidecar, compiler identity)\n";

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out.flush()) throw std::runtime_error("cannot write " + path.string() + ": " + std::strerror(errno));
}

// The shared object of `code`: verified bytes (never a path anyone else could swap) loaded and
// accepted only when its table is the one `code` describes.
std::optional<isd::Model> open_checked(const std::string& bytes, const EmittedCode& code, std::string& why) {
  void* handle = nullptr;
  std::shared_ptr<void> keep = detail::dlopen_bytes(bytes, code.name, &handle, why);
  if (!keep) return std::nullopt;
  auto entry = reinterpret_cast<isd_model_entry_fn>(::dlsym(handle, ISD_MODEL_ENTRY_SYMBOL));
  const isd_model* table = entry ? entry() : nullptr;
  if (table == nullptr) {
    why = "it exports no " ISD_MODEL_ENTRY_SYMBOL;
  } else if (table->abi_version != ISD_MODEL_ABI_VERSION) {
    why = "model ABI " + std::to_string(table->abi_version) + ", expected " + std::to_string(ISD_MODEL_ABI_VERSION);
  } else if (code.name != table->name || code.hash != table->source_hash) {
    why = "stale object: it holds '" + std::string(table->name) + "' hash " + table->source_hash + ", wanted '" +
          code.name + "' hash " + code.hash;
  } else {
    return isd::Model(table, std::move(keep));
  }
  return std::nullopt;
}

constexpr std::size_t kLargeSourceBytes = 256u << 10;  // compiles from about here on take a minute or more
constexpr std::size_t kMaxObjectBytes = 256u << 20;    // far above any model; refuses absurd files early

struct Compiled {
  std::string bytes;  // the object
  double seconds = 0;
};

// Compile `code` in a private temporary directory created inside `parent` and return the object's
// bytes. The directory is removed on return, and on SIGINT/SIGTERM while the compiler runs.
Compiled compile(const EmittedCode& code, const std::vector<std::string>& compiler, const fs::path& parent,
                 const std::string& reported_as) {
  const detail::PrivateBuildDir dir(parent, code.name);
  const fs::path& tmp = dir.path();
  const fs::path object = tmp / (code.name + ".so");
  detail::BuildCleanupOnSignal on_signal({(tmp / "isd" / "model.h").string(), (tmp / code.header_file).string(),
                                          (tmp / code.source_file).string(), object.string()},
                                         {(tmp / "isd").string(), tmp.string()});
  std::error_code ec;
  fs::create_directories(tmp / "isd", ec);
  write_file(tmp / "isd" / "model.h", detail::kModelHeaderText);
  write_file(tmp / code.header_file, code.header);
  write_file(tmp / code.source_file, code.source);
  std::vector<std::string> argv = compiler;
  for (const auto& f : compile_flags()) argv.push_back(f);
  for (const std::string& a :
       {std::string("-I"), tmp.string(), std::string("-o"), object.string(), (tmp / code.source_file).string()})
    argv.push_back(a);
  // A large model compiles for minutes (1.6 MB of C++ for 4 900 parameters: 5 minutes at -O3): say
  // so up front, and while any compile runs, how long it has run.
  if (code.source.size() >= kLargeSourceBytes)
    synth::detail::notify("compiling network '" + code.name + "' (" + std::to_string(code.source.size() / 1024) +
                          " kB of C++): this may take minutes");
  const synth::detail::Heartbeat heartbeat("compiling network '" + code.name + "'", std::chrono::seconds(15));
  const auto t0 = std::chrono::steady_clock::now();
  // A host that owns SIGINT (Python) asks for the end through support::abandon_requested(): the
  // compiler is stopped then, within 50 ms, instead of after the whole compile.
  std::mutex m;
  std::condition_variable cv;
  bool finished = false;
  pid_t child = 0;
  std::thread stopper([&] {
    std::unique_lock<std::mutex> lock(m);
    while (!finished) {
      if (support::abandon_requested() && child > 0) {
        ::kill(child, SIGTERM);
        child = 0;
      }
      cv.wait_for(lock, std::chrono::milliseconds(50));
    }
  });
  const auto join_stopper = [&] {
    {
      std::lock_guard<std::mutex> lock(m);
      finished = true;
    }
    cv.notify_all();
    stopper.join();
  };
  detail::ProcessResult r;
  try {
    r = detail::run_process(argv, [&](pid_t pid) {
      on_signal.set_child(pid);
      std::lock_guard<std::mutex> lock(m);
      child = pid;
    });
  } catch (...) {
    join_stopper();
    throw;
  }
  join_stopper();
  support::throw_if_abandoned();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!r.started)
    throw std::runtime_error("cannot run the C++ compiler '" + reported_as + "' to build network '" + code.name +
                             "': " + std::strerror(r.exec_errno) + " (set ISD_CXX to a working compiler)");
  if (r.exit_code != 0)
    throw std::runtime_error("the C++ compiler '" + reported_as + "' failed (exit status " +
                             std::to_string(r.exit_code) + ") compiling network '" + code.name + "':\n" + r.output);
  // The build directory is ours alone (mkdtemp, 0700); the compiler's own mode bits follow the umask.
  std::string why;
  std::optional<std::string> bytes = detail::read_trusted(object.string(), kMaxObjectBytes, false, why);
  if (!bytes)
    throw std::runtime_error("the C++ compiler '" + reported_as + "' wrote no usable object for network '" + code.name +
                             "' (" + why + ")");
  return Compiled{std::move(*bytes), seconds};
}

void warn(const LoadOptions& options, const std::string& message) {
  if (options.on_warning) {
    options.on_warning(message);
  } else {
    std::cerr << "isd: warning: " << message << '\n';
  }
}

}  // namespace

namespace {

// Leftovers of killed runs are swept once per process and cache directory.
void sweep_once(const fs::path& dir) {
  static std::mutex m;
  static std::set<std::string> swept;
  {
    std::lock_guard<std::mutex> lock(m);
    if (!swept.insert(dir.string()).second) return;
  }
  detail::remove_stale_leftovers(dir.string(), std::chrono::hours(1));
}

// The cached object `so` and its recorded digest, if every trust rule holds; else nullopt and why.
std::optional<std::string> read_cached(const fs::path& so, const fs::path& sum, std::string& why) {
  std::optional<std::string> bytes = detail::read_trusted(so.string(), kMaxObjectBytes, true, why);
  if (!bytes) return std::nullopt;
  std::string sum_why;
  std::optional<std::string> recorded = detail::read_trusted(sum.string(), 4096, true, sum_why);
  if (!recorded) {
    why = "its digest file " + sum.filename().string() + " is not usable (" + sum_why + ")";
    return std::nullopt;
  }
  if (recorded->size() < 64 || detail::sha256_hex(*bytes) != recorded->substr(0, 64)) {
    why = "its SHA-256 does not match the digest recorded when it was built";
    return std::nullopt;
  }
  return bytes;
}

}  // namespace

std::string target_march() {
  const std::string m = env("ISD_MARCH");
  if (m.empty()) return "native";
  // Passed as one argument, never through a shell; still, only a CPU name's characters.
  for (const char ch : m)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.'))
      throw std::runtime_error("ISD_MARCH='" + m +
                               "' is not a CPU name for -march= (letters, digits, '-', '_' and '.' only)");
  return m;
}

std::vector<std::string> compile_flags() {
  // $ISD_MARCH is read on every call, and the flags are part of every cache key and of the compiler
  // identity's, so objects for different targets never mix.
  return {"-std=c++17", "-O3", "-march=" + target_march(), "-fno-math-errno", "-fPIC", "-shared"};
}

std::string cache_directory(const LoadOptions& options) {
  if (!options.cache_dir.empty()) return options.cache_dir;
  if (std::string d = env("ISD_CACHE_DIR"); !d.empty()) return d;
  if (std::string d = env("XDG_CACHE_HOME"); !d.empty()) return d + "/isd";
  if (std::string d = env("HOME"); !d.empty()) return d + "/.cache/isd";
  throw std::runtime_error("no model cache directory: set ISD_CACHE_DIR (or XDG_CACHE_HOME or HOME)");
}

namespace detail {

std::pair<std::string, std::string> cache_for_use(const LoadOptions& options) {
  std::string dir;
  try {
    dir = cache_directory(options);
    make_private_dir(dir);
  } catch (const std::runtime_error& e) {
    return {dir, e.what()};
  }
  if (std::string bad = untrusted_cache_reason(dir); !bad.empty())
    return {dir, "the model cache " + dir + " is not private: " + bad};
  return {dir, ""};
}

}  // namespace detail

std::string resolve_network(const std::string& name_or_path) {
  if (name_or_path.find('/') != std::string::npos || ends_with(name_or_path, ".isd")) {
    if (!fs::exists(name_or_path)) throw std::runtime_error("network file '" + name_or_path + "' does not exist");
    return name_or_path;
  }
  std::vector<std::string> dirs;
  if (std::string d = env("ISD_NETWORKS_DIR"); !d.empty()) dirs.push_back(d);
  dirs.push_back(ISD_SOURCE_NETWORKS_DIR);
  dirs.push_back(ISD_INSTALL_NETWORKS_DIR);
  std::string searched;
  for (const auto& d : dirs) {
    const fs::path p = fs::path(d) / (name_or_path + ".isd");
    if (fs::exists(p)) return p.string();
    searched += "\n  " + p.string();
  }
  throw std::runtime_error("no network named '" + name_or_path + "'; looked for:" + searched);
}

isd::Model load_emitted(const EmittedCode& code, const LoadOptions& options, std::string* origin) {
  const std::string no_builtin_env = env("ISD_NO_BUILTIN");
  const bool no_builtin = options.no_builtin || (!no_builtin_env.empty() && no_builtin_env != "0");
  if (!no_builtin) {
    const isd_model* builtin = isd_generated_model(code.name.c_str());
    if (builtin != nullptr && code.hash == builtin->source_hash) {
      if (origin) *origin = "built-in";
      return isd::Model(builtin);
    }
  }
  if (code.source.find(ISD_MODEL_ENTRY_SYMBOL) == std::string::npos)
    throw std::invalid_argument("load_emitted: the code for '" + code.name +
                                "' was emitted without shared_object_entry");
  const std::string reported_as = detail::compiler_command(options);
  // No usable cache directory (no HOME, a read-only one) or an untrusted one: `bad` says why, and
  // the network is compiled privately without caching below.
  const auto [cache_dir, bad] = detail::cache_for_use(options);
  const fs::path dir = cache_dir;
  // Found once, on trusted ground only (compiler.h): never a `c++` that someone else could plant.
  const detail::Compiler resolved = detail::resolve_compiler(reported_as);
  const std::vector<std::string>& compiler = resolved.argv;

  std::uint64_t key = fnv1a64(kCacheFormat);
  key = fnv1a64(code.source, key);  // the generator's output: a new generator version is a new key
  key = fnv1a64(code.header, key);
  key = fnv1a64(detail::kModelHeaderText, key);
  for (const auto& w : compiler) key = fnv1a64(w + "\n", key);
  for (const auto& f : compile_flags()) key = fnv1a64(f + "\n", key);
  key = fnv1a64(detail::compiler_identity(resolved, bad.empty() ? dir.string() : std::string()), key);
  const std::string stem = detail::cache_stem(code.name, hex64(key));
  std::string why;
  if (!bad.empty()) {
    // Anyone else who can write here could plant an object: nothing in it is read, nothing written.
    // Without any usable cache directory (no HOME, a read-only one) the same private compile keeps
    // every network running.
    warn(options, bad + "; compiling network '" + code.name +
                      "' privately without caching (chmod 700 it, or set ISD_CACHE_DIR to a private folder of yours)");
    if (options.on_compile_start) options.on_compile_start(code.name);
    const Compiled c = compile(code, compiler, fs::temp_directory_path(), reported_as);
    if (options.on_compile) options.on_compile(CompileEvent{code.name, reported_as, "", c.seconds});
    if (auto m = open_checked(c.bytes, code, why)) {
      if (origin) *origin = "compiled";
      return *m;
    }
    throw std::runtime_error("the freshly compiled model of '" + code.name + "' does not load: " + why);
  }
  sweep_once(dir);
  // One compile per model at a time, across threads and processes; the others then find it cached.
  const detail::FileLock lock((dir / (stem + ".lock")).string());
  const fs::path so = dir / (stem + ".so");
  const fs::path sum = dir / (stem + ".so.sha256");
  std::error_code ec;
  if (fs::exists(fs::symlink_status(so, ec)) || fs::exists(fs::symlink_status(sum, ec))) {
    if (std::optional<std::string> bytes = read_cached(so, sum, why)) {
      if (auto m = open_checked(*bytes, code, why)) {
        if (origin) *origin = "cache";
        return *m;
      }
    }
    warn(options, "ignoring the cached model " + so.string() + ": " + why + "; rebuilding it");
    fs::remove(so, ec);  // the directory is ours, so even a foreign file or a FIFO can be unlinked
    fs::remove(sum, ec);
  }
  if (options.on_compile_start) options.on_compile_start(code.name);
  const Compiled c = compile(code, compiler, dir, reported_as);
  detail::write_private_atomic(so.string(), c.bytes);
  detail::write_private_atomic(sum.string(), detail::sha256_hex(c.bytes) + "  " + so.filename().string() + "\n");
  if (options.on_compile) options.on_compile(CompileEvent{code.name, reported_as, so.string(), c.seconds});
  if (auto m = open_checked(c.bytes, code, why)) {
    if (origin) *origin = "compiled";
    return *m;
  }
  throw std::runtime_error("the freshly compiled model " + so.string() + " does not load: " + why);
}

namespace {

// The emitted code of `text` from the emission cache, if an entry exists and every trust rule holds.
std::optional<EmittedCode> cached_emission(const fs::path& dir, const std::string& stem, const LoadOptions& options) {
  const fs::path entry = dir / (stem + ".emit"), sum = dir / (stem + ".emit.sha256");
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(entry, ec))) return std::nullopt;
  std::string why;
  if (std::optional<std::string> bytes = read_cached(entry, sum, why)) {
    if (std::optional<EmittedCode> code = detail::parse_emission(*bytes)) return code;
    why = "it is not a complete entry";
  }
  warn(options, "ignoring the cached emission " + entry.string() + ": " + why + "; deriving the network again");
  fs::remove(entry, ec);
  fs::remove(sum, ec);
  return std::nullopt;
}

void store_emission(const fs::path& dir, const std::string& stem, const EmittedCode& code) {
  const fs::path entry = dir / (stem + ".emit"), sum = dir / (stem + ".emit.sha256");
  const std::string bytes = detail::serialise_emission(code);
  detail::write_private_atomic(entry.string(), bytes);
  detail::write_private_atomic(sum.string(), detail::sha256_hex(bytes) + "  " + entry.filename().string() + "\n");
}

}  // namespace

namespace {

// GiNaC is not thread-safe (plain reference counts, shared flyweight numbers): the symbolic steps
// of concurrent loads take turns.
std::mutex& ginac_mutex() {
  static std::mutex m;
  return m;
}

bool env_flag(const char* name) {
  const std::string v = env(name);
  return !v.empty() && v != "0";
}

// The interpreted table of out's network (deriving it unless this load already did), or nothing
// when some expression has no numeric form (then the caller compiles). Under ginac_mutex().
std::optional<isd::Model> interpret(LoadedNetwork& out, const LoadOptions& options) {
  if (!out.derived_now) {
    out.derived = options.want_derived ? isd::synth::derive(out.network) : isd::synth::derive_linear(out.network);
    out.derived_now = true;
  }
  try {
    return interpreted_model(out.derived);
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

}  // namespace

LoadedNetwork load_network(const std::string& name_or_path, const LoadOptions& options) {
  LoadedNetwork out;
  const std::string path = resolve_network(name_or_path);
  // The file is read once: its bytes, with those of every part it uses and every fill (what
  // composition_text() holds), key the emission cache and are what gets parsed.
  const std::string text = isd::synth::read_network_file(path);
  fs::path dir;
  bool cache_usable = false;
  if (!options.want_derived) {
    const auto [d, bad] = detail::cache_for_use(options);  // load_emitted warns when it would compile
    dir = d;
    cache_usable = bad.empty();
  }
  EmittedCode code;
  std::optional<EmittedCode> hit;
  std::string stem;
  {
    // GiNaC is not thread-safe (plain reference counts, shared flyweight numbers): the symbolic
    // steps of concurrent loads take turns; the compile, the slow part, runs in parallel.
    std::lock_guard<std::mutex> lock(ginac_mutex());
    out.network = isd::synth::parse_network(text, path);  // cheap: no derivation
    isd::synth::fill_slots(out.network, options.fills);
    if (!options.inputs.empty()) isd::synth::add_inputs(out.network, options.inputs);
    // Linear answers need no generated code: a network with no built-in table of its name is
    // interpreted (interpreted.h), with no emission and no compile. A network that has one is
    // emitted as before, so that a current built-in table keeps being used; a stale one (an edited
    // copy under a shipped name) is interpreted below instead of compiled.
    const bool builtin_allowed = !options.no_builtin && !env_flag("ISD_NO_BUILTIN");
    const bool has_builtin = builtin_allowed && isd_generated_model(out.network.name.c_str()) != nullptr;
    if (options.interpret && !has_builtin) {
      if (std::optional<isd::Model> m = interpret(out, options)) {
        out.model = std::move(*m);
        out.origin = "interpreted";
        return out;
      }
    }
    stem = detail::cache_stem(fs::path(path).filename().string(),
                              detail::emission_key(isd::synth::composition_text(out.network), path));
    if (cache_usable) hit = cached_emission(dir, stem, options);
    if (hit) {
      code = std::move(*hit);
    } else {
      EmitOptions emit;
      emit.shared_object_entry = true;
      emit.transfer_functions = options.want_derived;  // the code never needs them (emit.h)
      code = emit_network(out.network, emit, &out.derived);
      out.derived_now = true;
    }
  }
  if (cache_usable && !hit) store_emission(dir, stem, code);
  if (options.interpret) {
    const isd_model* builtin = isd_generated_model(code.name.c_str());
    if (builtin == nullptr || code.hash != builtin->source_hash) {
      std::lock_guard<std::mutex> lock(ginac_mutex());  // interpret() may derive (an emission cache hit)
      if (std::optional<isd::Model> m = interpret(out, options)) {
        out.model = std::move(*m);
        out.origin = "interpreted";
        return out;
      }
    }
  }
  out.model = load_emitted(code, options, &out.origin);
  return out;
}

}  // namespace isd::codegen
