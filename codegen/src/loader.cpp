// The run-time loader: built-in table, or compile → cache → dlopen (see isd/codegen/loader.h).
#include "isd/codegen/loader.h"
#include "isd/codegen/emit_network.h"

#include "isd/generated/registry.h"
#include "process.h"

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <dlfcn.h>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <system_error>

namespace isd::codegen {
namespace detail {
extern const char* const kModelHeaderText;
}

namespace fs = std::filesystem;

namespace {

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
  if (!out.flush()) throw std::runtime_error("cannot write " + path.string());
}

// Load a shared object and accept it only when its table is the one `code` describes.
std::optional<isd::Model> open_checked(const fs::path& so, const EmittedCode& code, std::string& why) {
  void* handle = ::dlopen(so.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* e = ::dlerror();
    why = e ? e : "dlopen failed";
    return std::nullopt;
  }
  auto entry = reinterpret_cast<isd_model_entry_fn>(::dlsym(handle, ISD_MODEL_ENTRY_SYMBOL));
  const isd_model* table = entry ? entry() : nullptr;
  if (table == nullptr) {
    why = "no " ISD_MODEL_ENTRY_SYMBOL " in " + so.string();
  } else if (table->abi_version != ISD_MODEL_ABI_VERSION) {
    why = "model ABI " + std::to_string(table->abi_version) + ", expected " + std::to_string(ISD_MODEL_ABI_VERSION);
  } else if (code.name != table->name || code.hash != table->source_hash) {
    why = "stale object: it holds '" + std::string(table->name) + "' hash " + table->source_hash + ", wanted '" +
          code.name + "' hash " + code.hash;
  } else {
    std::shared_ptr<void> keep(handle, [](void* h) { ::dlclose(h); });
    return isd::Model(table, std::move(keep));
  }
  ::dlclose(handle);
  return std::nullopt;
}

// Compile `code` into `target` through a private temporary directory and an atomic rename.
void compile(const EmittedCode& code, const std::string& compiler, const fs::path& dir, const fs::path& target,
             const LoadOptions& options) {
  std::string templ = (dir / (".build-" + code.name + "-XXXXXX")).string();
  if (::mkdtemp(templ.data()) == nullptr)
    throw std::runtime_error("cannot create a build directory in the model cache " + dir.string() + ": " +
                             std::strerror(errno));
  const fs::path tmp = templ;
  struct Cleanup {
    fs::path p;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
  } cleanup{tmp};
  fs::create_directories(tmp / "isd");
  write_file(tmp / "isd" / "model.h", detail::kModelHeaderText);
  write_file(tmp / code.header_file, code.header);
  write_file(tmp / code.source_file, code.source);
  std::vector<std::string> argv{compiler};
  for (const auto& f : compile_flags()) argv.push_back(f);
  const fs::path object = tmp / (code.name + ".so");
  for (const std::string& a : {std::string("-I"), tmp.string(), std::string("-o"), object.string(), (tmp / code.source_file).string()})
    argv.push_back(a);
  const auto t0 = std::chrono::steady_clock::now();
  const detail::ProcessResult r = detail::run_process(argv, (tmp / "compiler.log").string());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!r.started)
    throw std::runtime_error("cannot run the C++ compiler '" + compiler + "' to build network '" + code.name +
                             "': " + std::strerror(r.exec_errno) + " (set ISD_CXX to a working compiler)");
  if (r.exit_code != 0)
    throw std::runtime_error("the C++ compiler '" + compiler + "' failed (exit status " + std::to_string(r.exit_code) +
                             ") compiling network '" + code.name + "':\n" + r.output);
  std::error_code ec;
  fs::rename(object, target, ec);
  if (ec) throw std::runtime_error("cannot move the compiled model into the cache (" + target.string() + "): " + ec.message());
  if (options.on_compile) options.on_compile(CompileEvent{code.name, compiler, target.string(), seconds});
}

}  // namespace

const std::vector<std::string>& compile_flags() {
  static const std::vector<std::string> flags{"-std=c++17", "-O3", "-march=native", "-fno-math-errno", "-fPIC", "-shared"};
  return flags;
}

std::string cache_directory(const LoadOptions& options) {
  if (!options.cache_dir.empty()) return options.cache_dir;
  if (std::string d = env("ISD_CACHE_DIR"); !d.empty()) return d;
  if (std::string d = env("XDG_CACHE_HOME"); !d.empty()) return d + "/isd";
  if (std::string d = env("HOME"); !d.empty()) return d + "/.cache/isd";
  throw std::runtime_error("no model cache directory: set ISD_CACHE_DIR (or XDG_CACHE_HOME or HOME)");
}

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
    throw std::invalid_argument("load_emitted: the code for '" + code.name + "' was emitted without shared_object_entry");
  std::string compiler = options.compiler;
  if (compiler.empty()) compiler = env("ISD_CXX");
  if (compiler.empty()) compiler = "c++";

  const fs::path dir = cache_directory(options);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create the model cache directory " + dir.string() + ": " + ec.message());
  std::uint64_t key = fnv1a64(code.source);
  key = fnv1a64(code.header, key);
  key = fnv1a64(detail::kModelHeaderText, key);
  key = fnv1a64(compiler, key);
  for (const auto& f : compile_flags()) key = fnv1a64(f + "\n", key);
  const fs::path so = dir / (code.name + "-" + hex64(key) + ".so");

  std::string why;
  if (fs::exists(so)) {
    if (auto m = open_checked(so, code, why)) {
      if (origin) *origin = "cache";
      return *m;
    }
    fs::remove(so, ec);  // corrupt or stale: never trusted, rebuilt below
  }
  compile(code, compiler, dir, so, options);
  if (auto m = open_checked(so, code, why)) {
    if (origin) *origin = "compiled";
    return *m;
  }
  throw std::runtime_error("the freshly compiled model " + so.string() + " does not load: " + why);
}

LoadedNetwork load_network(const std::string& name_or_path, const LoadOptions& options) {
  LoadedNetwork out;
  EmittedCode code;
  {
    // GiNaC is not thread-safe (plain reference counts, shared flyweight numbers): the symbolic
    // steps of concurrent loads take turns; the compile, the slow part, runs in parallel.
    static std::mutex ginac;
    std::lock_guard<std::mutex> lock(ginac);
    code = emit_network_file(resolve_network(name_or_path), EmitOptions{/*shared_object_entry=*/true}, &out.network,
                             &out.derived);
  }
  out.model = load_emitted(code, options, &out.origin);
  return out;
}

}  // namespace isd::codegen
