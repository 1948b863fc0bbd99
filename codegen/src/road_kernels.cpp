// The road-kernel printer: isd_model::simulate_road and simulate_road_batch, the whole held-noise
// RK4 loop of the augmented system with the rhs and output blocks printed inline (docs/codegen.md).
#include "emit_internal.hpp"

#include <string>
#include <vector>

namespace isd::codegen::detail {
namespace {

// Bindings for one stage: states → `xs[j]`, inputs → `us[k]`, cache as in `base`.
Bindings bind_stage(const DerivedModel& dm, const Bindings& base, const std::string& xs, const std::string& us) {
  Bindings b = base;
  for (size_t j = 0; j < dm.states.size(); ++j) b[dm.states[j]] = xs + "[" + std::to_string(j) + "]";
  for (size_t k = 0; k < dm.inputs.size(); ++k) b[dm.inputs[k]] = us + "[" + std::to_string(k) + "]";
  return b;
}

// The scalar kernel is one dependency chain (latency-bound): balanced sums.
std::string assign_scalar(const Bindings& b, const std::string& lhs, const std::vector<ex>& exprs,
                          const std::string& ind) {
  Block blk(b, "t", true);
  for (size_t i = 0; i < exprs.size(); ++i) blk.assign(lhs + "[" + std::to_string(i) + "]", exprs[i]);
  return blk.code(ind);
}

/// `for (int j = 0; j < NS; ++j) body` at indent `ind`.
std::string for_states(const std::string& NS, const std::string& ind, const std::string& body) {
  return ind + "for (int j = 0; j < " + NS + "; ++j) " + body + "\n";
}

// The road's stages of one step, exactly road_rk4(): q and q̇ at the four RK4 stages, and q_next.
// Shared by both kernels (the batch kernel computes them once per step for all members).
std::string road_stages(const std::string& ind, const std::string& w_k) {
  return ind + "const double gw = g * " + w_k + ";\n" + ind + "const double q1 = q, qd1 = -a * q1 + gw;\n" + ind +
         "const double q2 = q + h2 * qd1, qd2 = -a * q2 + gw;\n" + ind +
         "const double q3 = q + h2 * qd2, qd3 = -a * q3 + gw;\n" + ind +
         "const double q4 = q + h * qd3, qd4 = -a * q4 + gw;\n" + ind +
         "const double q_next = q + h6 * (qd1 + 2.0 * qd2 + 2.0 * qd3 + qd4);\n";
}

/// simulate_road: one member, the state in locals, the outputs' sums when recording.
std::string scalar_kernel(const KernelInputs& in) {
  const DerivedModel& dm = *in.dm;
  const size_t ns = dm.states.size(), ny = dm.outputs.size();
  const std::string NS = std::to_string(ns), NY = std::to_string(ny);
  auto bind = [&](const Bindings& base, const std::string& xs, const std::string& us) {
    return bind_stage(dm, base, xs, us);
  };
  auto loop = [&](const std::string& ind, const std::string& body) { return for_states(NS, ind, body); };
  auto assign = assign_scalar;
  // The scalar kernel's stage inputs u1…u4 = (q, q̇, 0).
  auto road = [&](const std::string& ind) {
    return road_stages(ind, "w[step]") + ind +
           "const double u1[3] = {q1, qd1, 0.0}, u2[3] = {q2, qd2, 0.0}, u3[3] = {q3, qd3, 0.0}, u4[3] = {q4, qd4, "
           "0.0};\n" +
           ind + "(void)u1, (void)u2, (void)u3, (void)u4;\n";
  };
  // The four stages and the update of the member state `xv` (local array).
  auto stages = [&](const Bindings& base, const std::string& xv, const std::string& ind) {
    const std::string in2 = ind + "  ";
    std::string s;
    s += ind + "double k1[" + NS + "], k2[" + NS + "], k3[" + NS + "], k4[" + NS + "], xt[" + NS + "];\n";
    s += ind + "{\n" + assign(bind(base, xv, "u1"), "k1", *in.f, in2) + ind + "}\n";
    s += loop(ind, "xt[j] = " + xv + "[j] + h2 * k1[j];");
    s += ind + "{\n" + assign(bind(base, "xt", "u2"), "k2", *in.f, in2) + ind + "}\n";
    s += loop(ind, "xt[j] = " + xv + "[j] + h2 * k2[j];");
    s += ind + "{\n" + assign(bind(base, "xt", "u3"), "k3", *in.f, in2) + ind + "}\n";
    s += loop(ind, "xt[j] = " + xv + "[j] + h * k3[j];");
    s += ind + "{\n" + assign(bind(base, "xt", "u4"), "k4", *in.f, in2) + ind + "}\n";
    return s;
  };

  std::string s;
  s += "template <bool Record>\n"
       "inline size_t simulate_road_t(const double* __restrict cache, double* __restrict z, const double* __restrict "
       "w,\n"
       "                              size_t steps, double dt, double a, double g, double blowup,\n"
       "                              double* __restrict sum_y, double* __restrict sum_y2) {\n"
       "  const double h = dt, h2 = 0.5 * h, h6 = h / 6.0;\n"
       "  double x[" +
       NS + "];\n" + loop("  ", "x[j] = z[j];") + "  double q = z[" + NS + "];\n";
  if (ny > 0)
    s += "  double sy[" + NY + "] = {}, sy2[" + NY +
         "] = {};\n"
         "  if (Record)\n    for (int o = 0; o < " +
         NY + "; ++o) sy[o] = sum_y[o], sy2[o] = sum_y2[o];\n";
  else
    s += "  (void)sum_y, (void)sum_y2;\n";
  s += "  size_t step = 0;\n  for (; step < steps; ++step) {\n" + road("    ");
  if (ny > 0)
    s += "    if (Record) {\n      double y[" + NY + "];\n" + assign(bind(*in.hot, "x", "u1"), "y", *in.h, "      ") +
         "      for (int o = 0; o < " + NY + "; ++o) sy[o] += y[o], sy2[o] += y[o] * y[o];\n    }\n";
  s += stages(*in.hot, "x", "    ");
  s += "    bool bad = false;\n"
       "    for (int j = 0; j < " +
       NS +
       "; ++j) {\n"
       "      x[j] += h6 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);\n"
       "      bad |= !(std::fabs(x[j]) <= blowup);  // also catches NaN\n"
       "    }\n"
       "    q = q_next;\n"
       "    if (bad || !(std::fabs(q) <= blowup)) break;\n"
       "  }\n" +
       loop("  ", "z[j] = x[j];") + "  z[" + NS + "] = q;\n";
  if (ny > 0) s += "  if (Record)\n    for (int o = 0; o < " + NY + "; ++o) sum_y[o] = sy[o], sum_y2[o] = sy2[o];\n";
  s += "  return step;\n}\n\n";
  s += "size_t simulate_road(const double* cache, double* z, const double* w, size_t steps, double dt, double a, "
       "double g,\n"
       "                     double blowup, double* sum_y, double* sum_y2) {\n"
       "  if (sum_y != nullptr && sum_y2 != nullptr)\n"
       "    return simulate_road_t<true>(cache, z, w, steps, dt, a, g, blowup, sum_y, sum_y2);\n"
       "  return simulate_road_t<false>(cache, z, w, steps, dt, a, g, blowup, nullptr, nullptr);\n}\n\n";

  return s;
}

/// simulate_road_batch_t and simulate_road_batch: the road's stages a chunk of steps at a time, then
/// each block of kLanes members through block_steps (printed by batch_kernel), with the members that
/// leave the bounds set aside at their step.
std::string batch_driver(const KernelInputs& in) {
  const size_t ny = in.dm->outputs.size(), nc = in.n_hot_cache;
  const std::string NS = std::to_string(in.dm->states.size()), NY = std::to_string(ny), NC = std::to_string(nc);
  std::string s;
  s += "template <bool Record>\n"
       "inline size_t simulate_road_batch_t(size_t count, const double* __restrict cache, double* __restrict x,\n"
       "                                    double* __restrict qp, const double* __restrict w, size_t steps, double "
       "dt,\n"
       "                                    double a, double g, double blowup, unsigned char* __restrict alive,\n"
       "                                    size_t* __restrict fail_step, double* __restrict sum_y,\n"
       "                                    double* __restrict sum_y2) {\n"
       "  const double h = dt, h2 = 0.5 * h, h6 = h / 6.0;\n"
       "  double road[8 * kChunk];\n"
       "  double q = *qp;\n"
       "  for (size_t done = 0; done < steps;) {\n"
       "    size_t len = steps - done < kChunk ? steps - done : kChunk;\n"
       "    bool road_out = false;\n"
       "    for (size_t s = 0; s < len; ++s) {  // the road's stages, as in the scalar kernel\n" +
       road_stages("      ", "w[done + s]") +
       "      double* r = road + 8 * s;\n"
       "      r[0] = q1, r[1] = qd1, r[2] = q2, r[3] = qd2, r[4] = q3, r[5] = qd3, r[6] = q4, r[7] = qd4;\n"
       "      q = q_next;\n"
       "      if (!(std::fabs(q) <= blowup)) {\n        len = s + 1;\n        road_out = true;\n        break;\n      "
       "}\n"
       "    }\n"
       "    for (size_t i0 = 0; i0 < count; i0 += kLanes) {\n"
       "      const size_t n = count - i0 < kLanes ? count - i0 : kLanes;\n"
       "      unsigned live = 0;\n"
       "      for (size_t l = 0; l < n; ++l) live |= (alive[i0 + l] != 0 ? 1u : 0u) << l;\n"
       "      if (live == 0) continue;\n"
       "      const unsigned entered = live;\n"
       "      LaneBlock b;  // dead and padding lanes are zero, so they stay finite\n"
       "      for (size_t l = 0; l < static_cast<size_t>(kLanes); ++l) {\n"
       "        const bool on = (live >> l) & 1u;\n";
  if (nc > 0) s += "        for (int k = 0; k < " + NC + "; ++k) b.c[k][l] = on ? cache[k * count + i0 + l] : 0.0;\n";
  s += "        for (int j = 0; j < " + NS + "; ++j) b.x[j][l] = on ? x[j * count + i0 + l] : 0.0;\n";
  if (ny > 0)
    s += "        for (int o = 0; o < " + NY +
         "; ++o) {\n"
         "          b.sy[o][l] = Record && on ? sum_y[o * count + i0 + l] : 0.0;\n"
         "          b.sy2[o][l] = Record && on ? sum_y2[o * count + i0 + l] : 0.0;\n"
         "        }\n";
  s +=
      "      }\n"
      "      // Fast: the chunk without a check per step. A member leaving the bounds is rare; then the\n"
      "      // segment is run again, stopping at the failure, the failed lanes are set aside, and the\n"
      "      // rest go on from there.\n"
      "      Lanes failed_x[" +
      NS +
      "];\n"
      "      size_t at = 0;\n"
      "      while (at < len) {\n"
      "        const LaneBlock start = b;\n"
      "        size_t taken = 0;\n"
      "        unsigned out = block_steps<Record, false>(b, road + 8 * at, len - at, h, blowup, live, &taken) & live;\n"
      "        if (out == 0) break;\n"
      "        b = start;\n"
      "        out = block_steps<Record, true>(b, road + 8 * at, len - at, h, blowup, live, &taken) & live;\n"
      "        for (size_t l = 0; l < n; ++l)\n"
      "          if ((out >> l) & 1u) {\n"
      "            for (int j = 0; j < " +
      NS +
      "; ++j) failed_x[j][l] = b.x[j][l];\n"
      "            fail_step[i0 + l] = done + at + taken - 1;\n"
      "          }\n"
      "        live &= ~out;\n"
      "        at += taken;\n"
      "      }\n"
      "      for (size_t l = 0; l < n; ++l) {\n"
      "        if (!((entered >> l) & 1u)) continue;\n"
      "        const bool ok = (live >> l) & 1u;\n"
      "        for (int j = 0; j < " +
      NS +
      "; ++j) x[j * count + i0 + l] = ok ? b.x[j][l] : failed_x[j][l];\n"
      "        if (!ok) {\n          alive[i0 + l] = 0;\n          continue;\n        }\n";
  if (ny > 0)
    s += "        if (Record)\n"
         "          for (int o = 0; o < " +
         NY +
         "; ++o) {\n"
         "            sum_y[o * count + i0 + l] = b.sy[o][l];\n"
         "            sum_y2[o * count + i0 + l] = b.sy2[o][l];\n"
         "          }\n";
  s += "      }\n"
       "    }\n"
       "    done += len;\n"
       "    if (road_out) {\n      *qp = q;\n      return done - 1;\n    }\n"
       "  }\n"
       "  *qp = q;\n"
       "  return steps;\n}\n\n";
  s += "size_t simulate_road_batch(size_t count, const double* cache, double* x, double* q, const double* w, size_t "
       "steps,\n"
       "                           double dt, double a, double g, double blowup, unsigned char* alive, size_t* "
       "fail_step,\n"
       "                           double* sum_y, double* sum_y2) {\n"
       "  if (sum_y != nullptr && sum_y2 != nullptr)\n"
       "    return simulate_road_batch_t<true>(count, cache, x, q, w, steps, dt, a, g, blowup, alive, fail_step, "
       "sum_y,\n"
       "                                       sum_y2);\n"
       "  return simulate_road_batch_t<false>(count, cache, x, q, w, steps, dt, a, g, blowup, alive, fail_step, "
       "nullptr,\n"
       "                                      nullptr);\n"
       "}\n";
  s += "\n";
  return s;
}

/// simulate_road_batch: the lane types and helpers and block_steps, the RK4 loop of one block of
/// members in vector registers (the driver around it is batch_driver's). One piece of C++ text with
/// the model's blocks spliced in at their places; cut further it would only scatter that text.
std::string batch_kernel(const KernelInputs& in) {
  const DerivedModel& dm = *in.dm;
  const size_t ns = dm.states.size(), ny = dm.outputs.size();
  const std::string NS = std::to_string(ns), NY = std::to_string(ny);
  auto bind = [&](const Bindings& base, const std::string& xs, const std::string& us) {
    return bind_stage(dm, base, xs, us);
  };
  auto loop = [&](const std::string& ind, const std::string& body) { return for_states(NS, ind, body); };

  std::string s;
  // ---- batch: blocks of kLanes members, each block's steps in SIMD registers ----
  // Members are independent, so a block of them is advanced step after step with its state held in
  // vector registers (GCC/Clang vector extensions: no intrinsics, any target), and the road's
  // stages, shared by all members, are computed once per chunk of steps. Every member runs the
  // same vector code, whatever its position (padding lanes are dead members), so a member's result
  // does not depend on how a population is split into calls or threads.
  const size_t nc = in.n_hot_cache;
  const std::string NC = std::to_string(nc);
  Bindings lanes_b = *in.hot;  // cache[k] → c[k] (the block's copy)
  for (auto& [sym, text] : lanes_b)
    if (text.rfind("cache[", 0) == 0) text = "c" + text.substr(5);
  // `lhs[i] = f_i` over Lanes values; a constant f_i is broadcast (a double is not a Lanes).
  auto vassign = [&](const Bindings& b, const std::string& lhs, const std::vector<ex>& exprs, const std::string& ind) {
    Block blk(b, "t", false);  // throughput-bound (the FP pipes are the limit): chained sums
    blk.set_vector_type("Lanes", "lanes");
    std::string consts;
    for (size_t i = 0; i < exprs.size(); ++i) {
      const std::string target = lhs + "[" + std::to_string(i) + "]";
      if (is_a<numeric>(exprs[i]))
        consts += ind + target + " = Lanes{} + " + format_double(ex_to<numeric>(exprs[i]).to_double()) + ";\n";
      else
        blk.assign(target, exprs[i]);
    }
    return blk.code(ind) + consts;
  };
  auto vstage = [&](const std::string& xs, const std::string& us, const std::string& ind) {
    return ind + "{\n" + vassign(bind(lanes_b, xs, us), "k", *in.f, ind + "  ") + ind + "}\n";
  };
  std::string record;
  if (ny > 0)
    record = "    if (Record) {\n      Lanes y[" + NY + "];\n" +
             vassign(bind(lanes_b, "x", "u1"), "y", *in.h, "      ") + "      for (int o = 0; o < " + NY +
             "; ++o) sy[o] += y[o], sy2[o] += y[o] * y[o];\n    }\n";
  const std::string steps_body =
      record + "    Lanes k[" + NS + "], acc[" + NS + "], xt[" + NS + "];\n" + vstage("x", "u1", "    ") +
      loop("    ", "acc[j] = k[j], xt[j] = x[j] + h2 * k[j];") + vstage("xt", "u2", "    ") +
      loop("    ", "acc[j] = acc[j] + 2.0 * k[j], xt[j] = x[j] + h2 * k[j];") + vstage("xt", "u3", "    ") +
      loop("    ", "acc[j] = acc[j] + 2.0 * k[j], xt[j] = x[j] + h * k[j];") + vstage("xt", "u4", "    ");
  // Lane-wise math for force laws that call functions (printed as lanes::f by the block above).
  std::string math;
  for (const char* fn : {"exp", "log", "sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "asinh",
                         "acosh", "atanh", "fabs", "sqrt"})
    if (steps_body.find("lanes::" + std::string(fn) + "(") != std::string::npos)
      math += "inline Lanes " + std::string(fn) + "(Lanes v) {\n  for (int l = 0; l < kLanes; ++l) v[l] = std::" + fn +
              "(v[l]);\n  return v;\n}\n";
  if (steps_body.find("lanes::isd_sign(") != std::string::npos)
    math +=
        "__attribute__((always_inline)) inline Lanes isd_sign(Lanes v) {\n  for (int l = 0; l < kLanes; ++l) v[l] = "
        "v[l] > 0.0 ? 1.0 : (v[l] < 0.0 ? "
        "-1.0 "
        ": v[l]);\n  return v;\n}\n";
  // max/min: overloads, not a template, each with its own loop and always inlined — GCC's -Wpsabi
  // about a template instantiated, or a constant-propagated clone (max(0, …)) emitted, at the end of
  // the file has no location and escapes the pragma below.
  for (const char* fn : {"fmax", "fmin"})
    if (steps_body.find("lanes::" + std::string(fn) + "(") != std::string::npos) {
      const std::string f = fn;
      for (const char* sig : {"Lanes v, Lanes e", "double a, Lanes e", "Lanes v, double b"}) {
        const std::string sg = sig;
        const std::string pre = sg[0] == 'd' ? "  Lanes v = Lanes{} + a;\n" : "";
        const std::string post = sg.back() == 'b' ? "  Lanes e = Lanes{} + b;\n" : "";
        math += "__attribute__((always_inline)) inline Lanes " + f + "(" + sg + ") {\n" + pre + post +
                "  for (int l = 0; l < kLanes; ++l) v[l] = std::" + f + "(v[l], e[l]);\n  return v;\n}\n";
      }
    }
  for (const char* fn : {"pow", "atan2"})
    if (steps_body.find("lanes::" + std::string(fn) + "(") != std::string::npos)
      math +=
          "template <class A, class B>\ninline Lanes " + std::string(fn) +
          "(A a, B b) {\n  Lanes v = Lanes{} + a, e = Lanes{} + b;\n  for (int l = 0; l < kLanes; ++l) v[l] = std::" +
          fn + "(v[l], e[l]);\n  return v;\n}\n";

  // kLanes (the block width) comes from the target block at the top of the file: one vector register
  // of doubles per value, so that a block's states, cache and sums stay in registers.
  s += "constexpr int kLanes = ISD_LANES;\n"
       "constexpr size_t kChunk = 256;  // steps whose road stages are computed at a time\n"
       "typedef double Lanes __attribute__((vector_size(8 * kLanes)));\n"
       "typedef decltype(Lanes{} < Lanes{}) LaneMask;\n"
       "static_assert(sizeof(LaneMask) == sizeof(long long) * kLanes, \"a lane mask is kLanes 64-bit integers\");\n\n"
       "inline unsigned lane_bits(const LaneMask& m) {\n"
       "  // Through a plain array: GCC 12 with -fsanitize=undefined warns that subscripting the mask\n"
       "  // uses an uninitialised value (it does not).\n"
       "  long long v[kLanes];\n"
       "  std::memcpy(v, &m, sizeof v);\n"
       "  unsigned bits = 0;\n"
       "  for (int l = 0; l < kLanes; ++l) bits |= (v[l] != 0 ? 1u : 0u) << l;\n"
       "  return bits;\n}\n\n";
  // The wrappers take and return a Lanes by value, which GCC warns (at them, at every call and at
  // the end of the file) may change ABI between targets with and without AVX-512 (-Wpsabi). They
  // have internal linkage and are inlined: no call crosses a translation unit, so there is no ABI
  // to keep. The warning is off from here to the end of the file (a push/pop would not cover the
  // notes GCC emits at the end).
  if (!math.empty())
    s += "#if defined(__GNUC__) && !defined(__clang__)\n"
         "#pragma GCC diagnostic ignored \"-Wpsabi\"\n#endif\n"
         "namespace lanes {\n" +
         math + "}  // namespace lanes\n\n";
  s += "struct LaneBlock {  // lane l holds member i0 + l\n";
  if (nc > 0) s += "  Lanes c[" + NC + "];\n";
  s += "  Lanes x[" + NS + "];\n";
  if (ny > 0) s += "  Lanes sy[" + NY + "], sy2[" + NY + "];\n";
  s += "};\n\n";
  s += "/// Advances the block by `steps` steps; road[8 s … 8 s + 7] = (q, q̇) at the four stages of step s.\n"
       "/// Returns the lanes (bits) that left the bounds on some step. StopAtBad: stops after the first\n"
       "/// step on which a lane of `live` did. *taken: the steps done.\n"
       "template <bool Record, bool StopAtBad>\n"
       "inline unsigned block_steps(LaneBlock& b, const double* __restrict road, size_t steps, double h, double "
       "blowup,\n"
       "                            unsigned live, size_t* taken) {\n"
       "  const double h2 = 0.5 * h, h6 = h / 6.0;\n"
       "  const Lanes bound = Lanes{} + blowup;\n";
  if (nc > 0) s += "  Lanes c[" + NC + "];\n  for (int k = 0; k < " + NC + "; ++k) c[k] = b.c[k];\n";
  s += "  Lanes x[" + NS + "];\n" + loop("  ", "x[j] = b.x[j];");
  if (ny > 0)
    s += "  Lanes sy[" + NY + "], sy2[" + NY +
         "];\n"
         "  if (Record)\n    for (int o = 0; o < " +
         NY + "; ++o) sy[o] = b.sy[o], sy2[o] = b.sy2[o];\n";
  s += "  // ok: the lanes whose states stayed within the bounds on every step so far; |x| by clearing the\n"
       "  // sign bit, so the test is three operations a state (NaN compares false, so it is caught).\n"
       "  const LaneMask magnitude = LaneMask{} + 0x7fffffffffffffffLL;\n"
       "  LaneMask ok = ~LaneMask{};\n"
       "  size_t step = 0;\n"
       "  while (step < steps) {\n"
       "    const double* r = road + 8 * step;\n"
       "    const Lanes u1[3] = {Lanes{} + r[0], Lanes{} + r[1], Lanes{}}, u2[3] = {Lanes{} + r[2], Lanes{} + r[3], "
       "Lanes{}};\n"
       "    const Lanes u3[3] = {Lanes{} + r[4], Lanes{} + r[5], Lanes{}}, u4[3] = {Lanes{} + r[6], Lanes{} + r[7], "
       "Lanes{}};\n"
       "    (void)u1, (void)u2, (void)u3, (void)u4;\n" +
       steps_body + "    for (int j = 0; j < " + NS +
       "; ++j) {\n"
       "      x[j] += h6 * (acc[j] + k[j]);  // h/6 (k1 + 2 k2 + 2 k3 + k4), summed in that order\n"
       "      ok &= (Lanes)((LaneMask)x[j] & magnitude) <= bound;\n"
       "    }\n"
       "    ++step;\n"
       "    if (StopAtBad && (lane_bits(~ok) & live) != 0) break;\n"
       "  }\n" +
       loop("  ", "b.x[j] = x[j];");
  if (ny > 0) s += "  if (Record)\n    for (int o = 0; o < " + NY + "; ++o) b.sy[o] = sy[o], b.sy2[o] = sy2[o];\n";
  s += "  *taken = step;\n  return lane_bits(~ok);\n}\n\n";

  s += batch_driver(in);
  return s;
}

}  // namespace

std::string road_kernels(const KernelInputs& in) { return scalar_kernel(in) + batch_kernel(in); }

}  // namespace isd::codegen::detail
