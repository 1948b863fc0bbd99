// The emitter: DerivedModel → NAME.h / NAME.cpp implementing the isd_model ABI (see isd/codegen/emit.h).
// emit_model() composes the steps: hoist every expression into the cache (hoist.cpp), print the
// ABI's functions, the road kernels (road_kernels.cpp) and linear_p (linear_p.cpp), then the table,
// and stamp the hash (hash.cpp).
#include "isd/codegen/emit.h"

#include "emit_internal.hpp"
#include "isd/codegen/user_text.h"
#include "isd/synth/implicit.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace isd::codegen {
namespace {

using namespace detail;

void check_model(const DerivedModel& dm) {
  auto fail = [&](const std::string& what) {
    throw std::invalid_argument("codegen: model '" + dm.name + "': " + what);
  };
  try {
    (void)emit_user_text(dm.name, UserText::Identifier);
  } catch (const std::invalid_argument&) {
    fail("the name is not an identifier [A-Za-z_][A-Za-z0-9_]*");
  }
  const size_t np = dm.params.size(), ns = dm.states.size(), ny = dm.outputs.size();
  if (dm.param_names.size() != np || dm.param_default.size() != np || dm.param_lo.size() != np ||
      dm.param_hi.size() != np)
    fail("parameter names, symbols, defaults and bounds differ in length");
  if (dm.state_names.size() != ns || dm.rhs.size() != ns) fail("state names, symbols and rhs differ in length");
  if (dm.output_names.size() != ny || dm.output_input_order.size() != ny)
    fail("output names, expressions and input orders differ in length");
  if (ns == 0) fail("the model has no states");
  for (double v : dm.param_default)
    if (!std::isfinite(v)) fail("a parameter default is not finite");
}

/// Every expression of the emitted functions with its parameter-only parts in the cache. The order
/// of hoisting fixes the cache: rhs and outputs first (the road kernels read only those entries),
/// then the Jacobians and the linearisation (checked for finiteness by prepare()), linear_p last.
struct Hoisted {
  std::vector<ex> f, h, fx, fu, fp, hx, hu, A, B, C, D;
  size_t n_hot_cache = 0, n_checked_cache = 0, n_cache = 0;
  Function lin_p;
};

Hoisted hoist_model(const DerivedModel& dm, CacheHoister& em) {
  const size_t ns = dm.states.size(), ny = dm.outputs.size();
  Hoisted hm;
  // Hoist every hot-path expression first: that fixes the cache; the blocks are printed afterwards.
  auto wrap = [&](const char* what, size_t i, auto&& f) {
    try {
      return f();
    } catch (const std::exception& e) {
      throw std::invalid_argument("codegen: model '" + dm.name + "', " + what + " " + std::to_string(i) + ": " +
                                  e.what());
    }
  };
  hm.f.resize(ns);
  hm.h.resize(ny);
  for (size_t i = 0; i < ns; ++i) hm.f[i] = wrap("rhs", i, [&] { return em.hoist(dm.rhs[i]); });
  for (size_t i = 0; i < ny; ++i) hm.h[i] = wrap("output", i, [&] { return em.hoist(dm.outputs[i]); });
  hm.n_hot_cache = em.cache_exprs().size();
  auto jacobian = [&](const std::vector<ex>& exprs, const auto& wrt, const char* what) {
    std::vector<ex> J;
    for (size_t i = 0; i < exprs.size(); ++i)
      for (const auto& s : wrt) J.push_back(wrap(what, i, [&] { return em.hoist(exprs[i].diff(s)); }));
    return J;
  };
  hm.fx = jacobian(dm.rhs, dm.states, "jac_x row");
  hm.fu = jacobian(dm.rhs, dm.inputs, "jac_u row");
  {
    // By a parameter, through M-form stand-ins too (e.diff(p) where there are none).
    const isd::synth::ParameterDerivative d_dp(dm);
    for (size_t i = 0; i < dm.rhs.size(); ++i)
      for (size_t k = 0; k < dm.params.size(); ++k)
        hm.fp.push_back(wrap("jac_p row", i, [&] { return em.hoist(d_dp(dm.rhs[i], k)); }));
  }
  hm.hx = jacobian(dm.outputs, dm.states, "out_jac_x row");
  hm.hu = jacobian(dm.outputs, dm.inputs, "out_jac_u row");
  exmap at_zero;
  for (const auto& s : dm.states) at_zero[s] = 0;
  for (const auto& s : dm.inputs) at_zero[s] = 0;
  auto at0 = [&](const std::vector<ex>& J, const char* what) {
    std::vector<ex> out;
    for (size_t i = 0; i < J.size(); ++i) out.push_back(wrap(what, i, [&] { return em.hoist(J[i].subs(at_zero)); }));
    return out;
  };
  // The linearisation reuses the raw derivatives (not the hoisted ones) so its entries are cache
  // entries of their own, evaluated exactly at x = 0, u = 0.
  auto raw_jacobian = [&](const std::vector<ex>& exprs, const auto& wrt) {
    std::vector<ex> J;
    for (const auto& e : exprs)
      for (const auto& s : wrt) J.push_back(e.diff(s));
    return J;
  };
  hm.A = at0(raw_jacobian(dm.rhs, dm.states), "A entry");
  hm.B = at0(raw_jacobian(dm.rhs, dm.inputs), "B entry");
  hm.C = at0(raw_jacobian(dm.outputs, dm.states), "C entry");
  hm.D = at0(raw_jacobian(dm.outputs, dm.inputs), "D entry");
  hm.n_checked_cache = em.cache_exprs().size();  // the entries prepare() checks for finiteness
  if (emits_linear_p(dm)) hm.lin_p = linear_p_function(dm, em);
  hm.n_cache = em.cache_exprs().size();
  return hm;
}

/// prepare(), rhs(), outputs(), the Jacobians, linear(), the batch functions and linear_p.
std::vector<Function> functions(const DerivedModel& dm, const CacheHoister& em, const Hoisted& hm) {
  auto block = [&](const Bindings& b, const std::string& lhs, const std::vector<ex>& exprs, const std::string& indent,
                   bool batch = false) {
    Block blk(b, "t", !batch);  // the batch loops are throughput-bound: chained sums
    for (size_t i = 0; i < exprs.size(); ++i)
      blk.assign(batch ? soa(lhs, i) : lhs + "[" + std::to_string(i) + "]", exprs[i]);
    return blk.code(indent);
  };

  // rhs() and outputs() compute every result before storing any: as far as the compiler knows, the
  // result array may alias x or the cache, and a store before the last load would make it read
  // them again from memory.
  auto hot_block = [&](const std::string& lhs, const std::vector<ex>& exprs) {
    Block blk(em.hot(), "t", true);
    for (size_t i = 0; i < exprs.size(); ++i) blk.assign("const double r" + std::to_string(i), exprs[i]);
    std::string s = blk.code("  ");
    for (size_t i = 0; i < exprs.size(); ++i)
      s += "  " + lhs + "[" + std::to_string(i) + "] = r" + std::to_string(i) + ";\n";
    return s;
  };

  // prepare(): the conditions first (nothing is computed from an inadmissible p), then the cache.
  std::string prep = implicit_prepare(dm, em.params());
  {
    Block conds(em.params(), "s");
    for (size_t k = 0; k < dm.conditions.size(); ++k)
      conds.assign("const double r" + std::to_string(k), dm.conditions[k].expr);
    prep += conds.code("  ");
    for (size_t k = 0; k < dm.conditions.size(); ++k)
      prep += "  if (!(std::isfinite(r" + std::to_string(k) + ") && r" + std::to_string(k) + " != 0.0)) return " +
              std::to_string(k + 1) + ";\n";
    prep += block(em.params(), "cache", em.cache_exprs(), "  ");
    if (hm.n_checked_cache > 0)
      prep += "  for (int k = 0; k < " + std::to_string(hm.n_checked_cache) +
              "; ++k)\n    if (!std::isfinite(cache[k])) return " + std::to_string(dm.conditions.size() + 1) + ";\n";
    prep += "  return 0;\n";
  }
  const std::string hot_args = "const double* cache, const double* x, const double* u, ";
  const std::string jac_args = "const double* p, const double* cache, const double* x, const double* u, double* J)";
  const std::string rb = "const double* __restrict cache, const double* __restrict x, const double* __restrict u, ";
  std::vector<Function> fns = {
      {"ISD_COLD int prepare(const double* p, double* cache)", {"p", "cache"}, prep},
      {"void rhs(" + hot_args + "double* dxdt)", {"cache", "x", "u"}, hot_block("dxdt", hm.f)},
      {"void outputs(" + hot_args + "double* y)", {"cache", "x", "u"}, hot_block("y", hm.h)},
      {"ISD_COLD void jac_x(" + jac_args, {"p", "cache", "x", "u"}, block(em.hot(), "J", hm.fx, "  ")},
      {"ISD_COLD void jac_u(" + jac_args, {"p", "cache", "x", "u"}, block(em.hot(), "J", hm.fu, "  ")},
      {"ISD_COLD void jac_p(" + jac_args, {"p", "cache", "x", "u"}, block(em.hot(), "J", hm.fp, "  ")},
      {"ISD_COLD void out_jac_x(" + jac_args, {"p", "cache", "x", "u"}, block(em.hot(), "J", hm.hx, "  ")},
      {"ISD_COLD void out_jac_u(" + jac_args, {"p", "cache", "x", "u"}, block(em.hot(), "J", hm.hu, "  ")},
      {"ISD_COLD void linear(const double* p, const double* cache, double* A, double* B, double* C, double* D)",
       {"p", "cache"},
       block(em.hot(), "A", hm.A, "  ") + block(em.hot(), "B", hm.B, "  ") + block(em.hot(), "C", hm.C, "  ") +
           block(em.hot(), "D", hm.D, "  ")},
      {"void rhs_batch(size_t count, " + rb + "double* __restrict dxdt)",
       {"cache", "x", "u"},
       block(em.batch(), "dxdt", hm.f, "    ", true),
       true},
      {"void outputs_batch(size_t count, " + rb + "double* __restrict y)",
       {"cache", "x", "u"},
       block(em.batch(), "y", hm.h, "    ", true),
       true},
  };
  if (emits_linear_p(dm)) fns.push_back(hm.lin_p);
  return fns;
}

/// The input metadata of ABI 4 (isd/model.h) and road_delays()/force_intensities(), for a model of
/// several inputs; nothing for a single-road model (its table is then the same text as before).
std::string input_metadata(const DerivedModel& dm, const CacheHoister& em) {
  if (!dm.several_inputs) return "";
  std::ostringstream src;
  auto names = [&](const char* var, const std::vector<std::string>& v) {
    if (v.empty()) return;
    src << "const char* const " << var << "[] = {"
        << list(v.size(), [&](size_t i) { return emit_user_text(v[i], UserText::StringLiteral); }) << "};\n";
  };
  names("kRoadNodes", dm.road_nodes);
  names("kTrackNames", dm.track_names);
  names("kForceNames", dm.force_names);
  names("kForceNodes", dm.force_nodes);
  if (!dm.road_track.empty())
    src << "const int kRoadTrack[] = {"
        << list(dm.road_track.size(), [&](size_t i) { return std::to_string(dm.road_track[i]); }) << "};\n\n";
  Bindings with_speed = em.params();
  with_speed[dm.speed] = "speed";
  auto function = [&](const std::string& signature, const std::vector<std::string>& args, const Bindings& b,
                      const std::string& out, const std::vector<ex>& exprs) {
    Block blk(b, "t");
    for (size_t i = 0; i < exprs.size(); ++i) blk.assign(out + "[" + std::to_string(i) + "]", exprs[i]);
    src << render(Function{signature, args, blk.code("  ")}) << "\n";
  };
  function("void road_delays(const double* p, double speed, double* tau)", {"p", "speed", "tau"}, with_speed, "tau",
           dm.road_delay);
  function("void force_intensities(const double* p, double* intensity)", {"p", "intensity"}, em.params(), "intensity",
           dm.force_intensity);
  return src.str();
}

/// The table's ABI 4 fields after linear_p (zero for a single-road model).
std::string input_table_fields(const DerivedModel& dm) {
  if (!dm.several_inputs) return ",\n    0, nullptr, nullptr, 0, nullptr, 0, nullptr, nullptr, nullptr, nullptr";
  auto arr = [&](bool has, const char* n) { return has ? std::string(n) : std::string("nullptr"); };
  const size_t nr = dm.road_nodes.size(), nt = dm.track_names.size(), nf = dm.force_names.size();
  return ",\n    " + std::to_string(nr) + ", " + arr(nr > 0, "kRoadNodes") + ", " + arr(nr > 0, "kRoadTrack") + ", " +
         std::to_string(nt) + ", " + arr(nt > 0, "kTrackNames") +
         ",  // n_roads, road_nodes, road_track, tracks\n    " + std::to_string(nf) + ", " +
         arr(nf > 0, "kForceNames") + ", " + arr(nf > 0, "kForceNodes") + ", road_delays, force_intensities";
}

/// NAME.h (without the banner).
std::string header_text(const DerivedModel& dm, size_t n_cache) {
  const std::string name = emit_user_text(dm.name, UserText::Identifier), NAME = upper(name);
  const size_t np = dm.params.size(), ns = dm.states.size(), ny = dm.outputs.size();
  std::ostringstream hd;
  hd << "#ifndef ISD_GENERATED_" << NAME << "_H\n#define ISD_GENERATED_" << NAME << "_H\n\n"
     << "#include \"isd/model.h\"\n\n"
     << "#define ISD_" << NAME << "_N_STATES " << ns << "\n#define ISD_" << NAME << "_N_PARAMS " << np
     << "\n#define ISD_" << NAME << "_N_OUTPUTS " << ny << "\n#define ISD_" << NAME << "_N_CACHE " << n_cache << "\n\n"
     << "#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n"
     << "/* The model table of network '" << name << "' (see isd/model.h). */\n"
     << "const isd_model* isd_model_" << name << "(void);\n\n"
     << "#ifdef __cplusplus\n}\n#endif\n\n#endif\n";

  return hd.str();
}

/// NAME.cpp (without the banner and the shared-object entry), with kHashPlaceholder for the hash.
std::string source_text(const DerivedModel& dm, const CacheHoister& em, const Hoisted& hm) {
  const size_t np = dm.params.size(), ns = dm.states.size(), ny = dm.outputs.size();
  std::vector<std::string> reasons;
  for (const auto& c : dm.conditions) reasons.push_back(c.reason);
  reasons.push_back("a parameter-derived coefficient is not finite (a parameter is NaN, infinite or out of range)");

  bool need_nan = false;
  auto bound = [&](double v) {
    if (std::isnan(v)) {
      need_nan = true;
      return std::string("kNaN");
    }
    return format_double(v);
  };
  const std::string lo = list(np, [&](size_t i) { return bound(dm.param_lo[i]); });
  const std::string hi = list(np, [&](size_t i) { return bound(dm.param_hi[i]); });

  std::ostringstream src;
  const std::string name = emit_user_text(dm.name, UserText::Identifier);
  src << "#include \"" << name
      << ".h\"\n\n#include <cmath>\n#include <cstddef>\n#include <cstring>\n#include <limits>\n\n"
      << "namespace {\n\n"
      // The batch kernel's block width for the target (ISD_COMPILED_TARGET of isd/model.h names
      // it), from the compiler's predefined macros, so one emitted text serves every machine. As
      // measured (docs/codegen.md): a block keeps about thirty values live; AVX-512's 32 registers
      // hold them at 8 lanes; on AVX2 (16 registers of 4) 8 lanes spill and 4 run 1.6x faster; with
      // SSE2 alone 4 lanes (two registers a value) beat 2 by 1.4x, the second register hiding the
      // step's latency.
      << "#if defined(__AVX512F__)\n#define ISD_LANES 8\n#else\n#define ISD_LANES 4\n#endif\n"
         // The per-design functions (prepare, the Jacobians, the linearisation and its parameter
         // derivatives) are straight-line code called once a design, never a step, and most of the
         // text of a big model: compiled -O1 they take about half the compile time of -O3 (half car
         // 1.66 s -> 0.99 s of CPU) at no measurable cost to a covariance evaluation, whose time is
         // the Lyapunov solve. Only GCC has the attribute; clang compiles them as the rest.
         "#if defined(__GNUC__) && !defined(__clang__)\n"
         "#define ISD_COLD __attribute__((optimize(\"O1\")))\n"
         "#else\n"
         "#define ISD_COLD\n"
         "#endif\n\n";
  if (need_nan) src << "constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();\n\n";
  auto names = [&](const char* var, const std::vector<std::string>& v) {
    if (v.empty()) return;
    src << "const char* const " << var << "[] = {"
        << list(v.size(), [&](size_t i) { return emit_user_text(v[i], UserText::StringLiteral); }) << "};\n";
  };
  names("kStateNames", dm.state_names);
  names("kParamNames", dm.param_names);
  names("kOutputNames", dm.output_names);
  names("kReasons", reasons);
  if (np > 0) {
    src << "const double kParamDefault[] = {" << list(np, [&](size_t i) { return format_double(dm.param_default[i]); })
        << "};\n";
    src << "const double kParamLo[] = {" << lo << "};\n";
    src << "const double kParamHi[] = {" << hi << "};\n";
  }
  if (ny > 0)
    src << "const int kOutputInputOrder[] = {"
        << list(ny, [&](size_t i) { return std::to_string(dm.output_input_order[i]); }) << "};\n";
  src << "\n";
  std::string bodies;
  for (const auto& fn : functions(dm, em, hm)) bodies += render(fn) + "\n";
  // sign(u) with sign(0) = 0 (and NaN kept): the one non-smooth function <cmath> lacks.
  if (bodies.find("isd_sign(") != std::string::npos)
    src << "inline double isd_sign(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : v); }\n\n";
  src << bodies;
  // The fused road kernels drive one road; a model of several inputs runs the generic loop.
  if (!dm.several_inputs) src << road_kernels({&dm, &em.hot(), &hm.f, &hm.h, hm.n_hot_cache});
  src << input_metadata(dm, em);
  auto arr = [&](bool has, const char* n) { return has ? std::string(n) : std::string("nullptr"); };
  src << "const isd_model kModel = {\n"
      << "    ISD_MODEL_ABI_VERSION,\n"
      << "    " << emit_user_text(dm.name, UserText::StringLiteral) << ",\n"
      << "    \"" << kHashPlaceholder << "\",\n"
      << "    " << ns << ", " << np << ", " << ny << ", " << hm.n_cache
      << ",  // n_states, n_params, n_outputs, n_cache\n"
      << "    kStateNames, " << arr(np > 0, "kParamNames") << ", " << arr(ny > 0, "kOutputNames") << ",\n"
      << "    " << arr(np > 0, "kParamDefault") << ", " << arr(np > 0, "kParamLo") << ", " << arr(np > 0, "kParamHi")
      << ",\n"
      << "    " << dm.input_order << ", " << arr(ny > 0, "kOutputInputOrder") << ", "
      << (dm.nonlinear ? (dm.nonsmooth ? 2 : 1) : 0) << ",  // input_order, output_input_order, is_nonlinear\n"
      << "    prepare, " << reasons.size() << ", kReasons,\n"
      << "    rhs, outputs, jac_x, jac_u, jac_p, out_jac_x, out_jac_u, linear, rhs_batch, outputs_batch,\n"
      << (dm.several_inputs ? "    nullptr, nullptr,  // no fused road kernels: several inputs\n"
                            : "    simulate_road, simulate_road_batch,\n")
      << "    " << (emits_linear_p(dm) ? "linear_p" : "nullptr") << input_table_fields(dm) << ",\n"
      << "    ISD_COMPILED_TARGET, " << (dm.several_inputs ? "0" : "kLanes") << ",  // target, batch_lanes\n};\n\n"
      << "}  // namespace\n\n"
      << "extern \"C\" const isd_model* isd_model_" << name << "(void) { return &kModel; }\n";

  return src.str();
}

/// The "generated — do not edit" lines that open both files; not part of the hash. The file name is
/// user text: it goes through the comment whitelist (a newline in it would end the comment).
std::string banner(const DerivedModel& dm) {
  const std::string file =
      dm.file.empty() ? std::string("<string>") : emit_user_text(basename_of(dm.file), UserText::Comment);
  return "// generated by isd-codegen from " + file +
         " — do not edit.\n"
         "// Regenerate with `isd codegen NETWORK.isd -o DIR` (for generated/: the `regenerate` target).\n";
}

}  // namespace

EmittedCode emit_model(const DerivedModel& dm, const EmitOptions& options) {
  check_model(dm);
  CacheHoister em(dm);
  const Hoisted hm = hoist_model(dm, em);
  const std::string hd = header_text(dm, hm.n_cache);
  std::string body = source_text(dm, em, hm);
  EmittedCode out;
  out.name = emit_user_text(dm.name, UserText::Identifier);
  out.header_file = out.name + ".h";
  out.source_file = out.name + ".cpp";
  out.n_cache = static_cast<int>(hm.n_cache);
  out.hash = stamp_hash(hd, body);
  if (options.shared_object_entry)
    body +=
        "\n// Entry point of a run-time compiled shared object (ISD_MODEL_ENTRY_SYMBOL).\n"
        "extern \"C\" const isd_model* isd_model_entry(void) { return &kModel; }\n";
  const std::string top = banner(dm);
  out.header = top + hd;
  out.source = top + body;
  return out;
}

}  // namespace isd::codegen
