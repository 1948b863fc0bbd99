// isd/codegen/loader.h — load a network by name or path as a compiled model, compiling it at run time
// when it is not built in.
//
// load_network(): parse → derive → emit. When the built-in table (generated/) of the same name has the
// same source_hash as the emitted code, it is used directly (origin "built-in"). Otherwise the emitted
// source is compiled with the system compiler into a shared object, cached, and dlopen()ed (origin
// "compiled" on a fresh compile, "cache" when a cached object was reused).
//
// The cache: $ISD_CACHE_DIR, else $XDG_CACHE_HOME/isd, else ~/.cache/isd, created 0700. One object per
// model, NAME-KEY.so, with its SHA-256 in NAME-KEY.so.sha256; KEY = FNV-1a 64 of (cache format, source,
// header, model.h, compiler command, flags, the compiler's predefined macros under those flags — its
// version and the instruction set -march=native resolved to). An object is loaded only when the
// directory and both files belong to the effective user and no one else can write them, and the
// object's bytes match the recorded digest; the checked bytes themselves are loaded (from a memory
// file), so nothing runs before the checks. Anything else is rebuilt, with a warning; a cache directory
// that is not private is not used at all (a private compile in $TMPDIR). See docs/codegen.md.
#pragma once

#include "isd/codegen/emit.h"
#include "isd/model.hpp"
#include "isd/synth/derive.h"
#include "isd/synth/network.h"

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace isd::codegen {

/// Reported once per actual compiler run.
struct CompileEvent {
  std::string model;     ///< network name
  std::string compiler;  ///< as given, e.g. "c++" or "ccache g++"
  std::string object;    ///< the cached shared object written; empty when the cache was bypassed
  double seconds = 0;    ///< wall time of the compiler run
};

struct LoadOptions {
  /// Never use the built-in tables (as ISD_NO_BUILTIN=1 does): always go through the compiler/cache.
  bool no_builtin = false;
  /// Overrides $ISD_CACHE_DIR / $XDG_CACHE_HOME / ~/.cache/isd when not empty.
  std::string cache_dir;
  /// Overrides $ISD_CXX (default "c++") when not empty. Split on blanks (no shell, no quoting), so a
  /// launcher works: "ccache g++".
  std::string compiler;
  /// Called after each compiler run (not on cache hits or built-ins); the CLI decides what to print.
  std::function<void(const CompileEvent&)> on_compile;
  /// Called with the network's name just before each compiler run, so that a caller can say why the
  /// next seconds pass (the CLI prints "isd: compiling network …").
  std::function<void(const std::string& model)> on_compile_start;
  /// Receives each warning (an untrusted cache entry or directory that is being bypassed); when
  /// empty, warnings go to stderr as "isd: warning: ...".
  std::function<void(const std::string&)> on_warning;
  /// Fill LoadedNetwork::derived. Without it, a network whose text was loaded before is not derived
  /// again: its emitted code comes from the emission cache (keyed by the file's text, its name and
  /// the generator's fingerprint), so a repeated load does no GiNaC work beyond parsing. The CLI
  /// turns it off; it stays on by default for callers that use the derived model.
  bool want_derived = true;
  /// Slots to fill before deriving, (slot, file or shipped part name), as `--fill SLOT=FILE`
  /// (isd/synth/compose.h fill_slots(); relative paths from the working directory).
  std::vector<std::pair<std::string, std::string>> fills;
  /// For linear answers only (covariance, frequency responses, modes, H∞): a network without a
  /// current built-in table is not emitted or compiled but interpreted (isd/codegen/interpreted.h,
  /// origin "interpreted"), which needs no compiler; only where an expression has no numeric form
  /// is it compiled as without this flag. Such a model has no fused road kernels: time simulation
  /// should load without it.
  bool interpret = false;
  /// Inputs added after the fills, as `--input "NAME NODE QUANTITY KIND …"` (isd/synth/network.h
  /// add_inputs(); docs/inputs.md).
  std::vector<std::string> inputs;
};

struct LoadedNetwork {
  isd::synth::Network network;
  /// Empty when !want_derived and the emission came from the cache; without want_derived it has no
  /// transfer functions (derive_linear: the emitted code does not need them).
  isd::synth::DerivedModel derived;
  isd::Model model;          ///< keeps the shared object loaded
  std::string origin;        ///< "built-in", "compiled", "cache" or "interpreted" (LoadOptions::interpret)
  bool derived_now = false;  ///< whether this load ran the derivation (false: emission cache hit)
};

/// Load a network file (a path, or a name containing no '/' and not ending in ".isd" that is looked
/// up as NAME.isd in $ISD_NETWORKS_DIR, then the source tree's networks/, then the install share dir).
/// Throws isd::synth::Error for a bad network file, std::runtime_error when the file is not found, the
/// compiler cannot be run or fails (the message names the compiler and holds its stderr), or a freshly
/// compiled object does not load. Concurrent calls are safe (the GiNaC steps are serialised, the
/// compiles run in parallel); the returned GiNaC objects are, like all of GiNaC, not thread-safe.
LoadedNetwork load_network(const std::string& name_or_path, const LoadOptions& options = {});

/// The file load_network() would read for `name_or_path`; throws std::runtime_error listing the
/// places searched when a short name is not found.
std::string resolve_network(const std::string& name_or_path);

/// A model from emitted code: built-in when allowed and the hash matches, else compiled/cached.
/// `code` must have been emitted with shared_object_entry = true. `origin` receives the origin.
isd::Model load_emitted(const EmittedCode& code, const LoadOptions& options = {}, std::string* origin = nullptr);

/// The directory compiled models are cached in (not created; load_emitted() creates it 0700).
std::string cache_directory(const LoadOptions& options = {});

/// The compiler flags used for run-time compiles (-march= from target_march()).
std::vector<std::string> compile_flags();

/// The -march= value of the run-time compiles: $ISD_MARCH (e.g. x86-64-v3 to build for, or measure,
/// an AVX2 machine of a cluster from an AVX-512 one), else "native". Throws std::runtime_error for a
/// value that is not a CPU name.
std::string target_march();

}  // namespace isd::codegen
