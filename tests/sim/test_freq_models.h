// tests/sim/test_freq_models.h — small hand-written isd_model tables for the frequency-response tests.
//
// oscillator: a 1-DOF mass on the road,
//   (m + b) v̇ = −k z − k3 z³ − c (v − α q̇) + b q̈,   z = x − q,
// i.e. a (cubic) spring to the road, a damper whose far end is the road (α = 1) or the ground (α = 0,
// a "skyhook"), and an inerter b to the road. The three road inputs q, q̇, q̈ all enter, so the
// B0/B1/B2 and D0/D2 columns of the linear response are exercised. Its linear transfer function is
//   X/Q = (k + jωcα − ω²b) / (k + jωc − ω²(m + b)).
// A spring that breaks (rhs NaN) when |z| > zmax > 0 gives a model whose steady state cannot be
// computed, to exercise the failure paths.
//
// statespace: dx/dt = A x + B u, y = C x + D u with every entry a parameter (n = 6, 3 outputs), to
// test the Hessenberg solver against a dense complex solve.
#pragma once

#include "isd/model.h"

#include <cmath>
#include <cstdio>
#include <cstddef>
#include <limits>

namespace freq_test {

// ───────────── oscillator ─────────────
// p: m k k3 c alpha b zmax;  cache: 1/(m+b) k k3 c alpha b zmax
enum { kM, kK, kK3, kC, kAlpha, kB, kZmax, kOscParams };
inline const char* const osc_states[] = {"x", "v"};
inline const char* const osc_params[] = {"m", "k", "k3", "c", "alpha", "b", "zmax"};
inline const char* const osc_outputs[] = {"X", "Z", "ACC", "F"};
inline const double osc_default[] = {300.0, 20000.0, 0.0, 1500.0, 0.0, 0.0, 0.0};
inline const double osc_bounds[] = {NAN, NAN, NAN, NAN, NAN, NAN, NAN};
inline const int osc_out_order[] = {-1, 0, 2, 0};
inline const char* const osc_reasons[] = {"total inertance m + b must be > 0"};

inline int osc_prepare(const double* p, double* cache) {
  if (!(p[kM] + p[kB] > 0.0)) return 1;
  cache[0] = 1.0 / (p[kM] + p[kB]);
  for (int i = 1; i < kOscParams; ++i) cache[i] = p[i];
  return 0;
}
inline double osc_vdot(const double* c, const double* x, const double* u) {
  const double z = x[0] - u[0];
  if (c[kZmax] > 0.0 && std::abs(z) > c[kZmax]) return std::numeric_limits<double>::quiet_NaN();
  return c[0] * (-c[kK] * z - c[kK3] * z * z * z - c[kC] * (x[1] - c[kAlpha] * u[1]) + c[kB] * u[2]);
}
inline void osc_rhs(const double* c, const double* x, const double* u, double* dx) {
  dx[0] = x[1];
  dx[1] = osc_vdot(c, x, u);
}
inline void osc_outputs_fn(const double* c, const double* x, const double* u, double* y) {
  const double z = x[0] - u[0];
  y[0] = x[0];
  y[1] = z;
  y[2] = osc_vdot(c, x, u);
  y[3] = c[kK] * z + c[kK3] * z * z * z;
}
inline void osc_jac_x(const double*, const double* c, const double* x, const double* u, double* J) {
  const double z = x[0] - u[0];
  J[0] = 0.0;
  J[1] = 1.0;
  J[2] = -c[0] * (c[kK] + 3.0 * c[kK3] * z * z);
  J[3] = -c[0] * c[kC];
}
inline void osc_jac_u(const double*, const double* c, const double* x, const double* u, double* J) {
  const double z = x[0] - u[0];
  J[0] = J[1] = J[2] = 0.0;
  J[3] = c[0] * (c[kK] + 3.0 * c[kK3] * z * z);
  J[4] = c[0] * c[kC] * c[kAlpha];
  J[5] = c[0] * c[kB];
}
inline void osc_jac_p(const double*, const double* c, const double* x, const double* u, double* J) {
  const double z = x[0] - u[0];
  const double g = -c[kK] * z - c[kK3] * z * z * z - c[kC] * (x[1] - c[kAlpha] * u[1]) + c[kB] * u[2];
  for (int i = 0; i < kOscParams; ++i) J[i] = 0.0;
  double* r = J + kOscParams;
  r[kM] = -c[0] * c[0] * g;
  r[kK] = -c[0] * z;
  r[kK3] = -c[0] * z * z * z;
  r[kC] = -c[0] * (x[1] - c[kAlpha] * u[1]);
  r[kAlpha] = c[0] * c[kC] * u[1];
  r[kB] = -c[0] * c[0] * g + c[0] * u[2];
  r[kZmax] = 0.0;
}
inline void osc_out_jac_x(const double* p, const double* c, const double* x, const double* u, double* J) {
  const double z = x[0] - u[0];
  double jx[4];
  osc_jac_x(p, c, x, u, jx);
  J[0] = 1.0, J[1] = 0.0;
  J[2] = 1.0, J[3] = 0.0;
  J[4] = jx[2], J[5] = jx[3];
  J[6] = c[kK] + 3.0 * c[kK3] * z * z, J[7] = 0.0;
}
inline void osc_out_jac_u(const double* p, const double* c, const double* x, const double* u, double* J) {
  const double z = x[0] - u[0];
  double ju[6];
  osc_jac_u(p, c, x, u, ju);
  for (int i = 0; i < 12; ++i) J[i] = 0.0;
  J[3] = -1.0;
  J[6] = ju[3], J[7] = ju[4], J[8] = ju[5];
  J[9] = -(c[kK] + 3.0 * c[kK3] * z * z);
}
inline void osc_linear(const double* p, const double* c, double* A, double* B, double* C, double* D) {
  const double zero[3] = {0.0, 0.0, 0.0};
  osc_jac_x(p, c, zero, zero, A);
  osc_jac_u(p, c, zero, zero, B);
  osc_out_jac_x(p, c, zero, zero, C);
  osc_out_jac_u(p, c, zero, zero, D);
}
inline void osc_rhs_batch(size_t count, const double* cache, const double* x, const double* u, double* dx) {
  for (size_t i = 0; i < count; ++i) {
    double ci[kOscParams], xi[2] = {x[i], x[count + i]}, ui[3] = {u[i], u[count + i], u[2 * count + i]}, d[2];
    for (int k = 0; k < kOscParams; ++k) ci[k] = cache[k * count + i];
    osc_rhs(ci, xi, ui, d);
    dx[i] = d[0];
    dx[count + i] = d[1];
  }
}
inline void osc_outputs_batch(size_t count, const double* cache, const double* x, const double* u, double* y) {
  for (size_t i = 0; i < count; ++i) {
    double ci[kOscParams], xi[2] = {x[i], x[count + i]}, ui[3] = {u[i], u[count + i], u[2 * count + i]}, yi[4];
    for (int k = 0; k < kOscParams; ++k) ci[k] = cache[k * count + i];
    osc_outputs_fn(ci, xi, ui, yi);
    for (int o = 0; o < 4; ++o) y[o * count + i] = yi[o];
  }
}

inline const isd_model oscillator_model = {ISD_MODEL_ABI_VERSION,
                                           "oscillator",
                                           "",
                                           2,
                                           kOscParams,
                                           4,
                                           kOscParams,
                                           osc_states,
                                           osc_params,
                                           osc_outputs,
                                           osc_default,
                                           osc_bounds,
                                           osc_bounds,
                                           2,
                                           osc_out_order,
                                           1,
                                           osc_prepare,
                                           1,
                                           osc_reasons,
                                           osc_rhs,
                                           osc_outputs_fn,
                                           osc_jac_x,
                                           osc_jac_u,
                                           osc_jac_p,
                                           osc_out_jac_x,
                                           osc_out_jac_u,
                                           osc_linear,
                                           osc_rhs_batch,
                                           osc_outputs_batch,
                                           nullptr,
                                           nullptr,  // no fused road kernels: the generic simulator
                                           nullptr,  // no linear_p
                                           0,        // one road (ABI 4 input metadata unused)
                                           nullptr,
                                           nullptr,
                                           0,
                                           nullptr,
                                           0,
                                           nullptr,
                                           nullptr,
                                           nullptr,
                                           nullptr,
                                           "",
                                           0};

// ───────────── statespace ─────────────
constexpr int kSsN = 6, kSsNy = 3;
constexpr int kSsA = 0, kSsB = kSsA + kSsN * kSsN, kSsC = kSsB + kSsN * 3, kSsD = kSsC + kSsNy * kSsN,
              kSsParams = kSsD + kSsNy * 3;
inline const char* const ss_states[] = {"s0", "s1", "s2", "s3", "s4", "s5"};
inline const char* const ss_outputs[] = {"y0", "y1", "y2"};
inline const char* const* ss_param_names() {
  static char names[kSsParams][16];  // "p" and up to 11 characters of an int, and the NUL
  static const char* ptrs[kSsParams];
  for (int i = 0; i < kSsParams; ++i) {
    std::snprintf(names[i], sizeof names[i], "p%d", i);
    ptrs[i] = names[i];
  }
  return ptrs;
}
inline int ss_prepare(const double* p, double* cache) {
  for (int i = 0; i < kSsParams; ++i) cache[i] = p[i];
  return 0;
}
inline void ss_rhs(const double* c, const double* x, const double* u, double* dx) {
  for (int i = 0; i < kSsN; ++i) {
    double s = 0.0;
    for (int j = 0; j < kSsN; ++j) s += c[kSsA + i * kSsN + j] * x[j];
    for (int j = 0; j < 3; ++j) s += c[kSsB + i * 3 + j] * u[j];
    dx[i] = s;
  }
}
inline void ss_outputs_fn(const double* c, const double* x, const double* u, double* y) {
  for (int i = 0; i < kSsNy; ++i) {
    double s = 0.0;
    for (int j = 0; j < kSsN; ++j) s += c[kSsC + i * kSsN + j] * x[j];
    for (int j = 0; j < 3; ++j) s += c[kSsD + i * 3 + j] * u[j];
    y[i] = s;
  }
}
inline void ss_jac_x(const double*, const double* c, const double*, const double*, double* J) {
  for (int i = 0; i < kSsN * kSsN; ++i) J[i] = c[kSsA + i];
}
inline void ss_jac_u(const double*, const double* c, const double*, const double*, double* J) {
  for (int i = 0; i < kSsN * 3; ++i) J[i] = c[kSsB + i];
}
inline void ss_jac_p(const double*, const double*, const double* x, const double* u, double* J) {
  for (int i = 0; i < kSsN * kSsParams; ++i) J[i] = 0.0;
  for (int i = 0; i < kSsN; ++i) {
    for (int j = 0; j < kSsN; ++j) J[i * kSsParams + kSsA + i * kSsN + j] = x[j];
    for (int j = 0; j < 3; ++j) J[i * kSsParams + kSsB + i * 3 + j] = u[j];
  }
}
inline void ss_out_jac_x(const double*, const double* c, const double*, const double*, double* J) {
  for (int i = 0; i < kSsNy * kSsN; ++i) J[i] = c[kSsC + i];
}
inline void ss_out_jac_u(const double*, const double* c, const double*, const double*, double* J) {
  for (int i = 0; i < kSsNy * 3; ++i) J[i] = c[kSsD + i];
}
inline void ss_linear(const double* p, const double* c, double* A, double* B, double* C, double* D) {
  ss_jac_x(p, c, nullptr, nullptr, A);
  ss_jac_u(p, c, nullptr, nullptr, B);
  ss_out_jac_x(p, c, nullptr, nullptr, C);
  ss_out_jac_u(p, c, nullptr, nullptr, D);
}
inline void ss_rhs_batch(size_t count, const double* cache, const double* x, const double* u, double* dx) {
  for (size_t k = 0; k < count; ++k) {
    double ck[kSsParams], xk[kSsN], uk[3], d[kSsN];
    for (int i = 0; i < kSsParams; ++i) ck[i] = cache[i * count + k];
    for (int i = 0; i < kSsN; ++i) xk[i] = x[i * count + k];
    for (int i = 0; i < 3; ++i) uk[i] = u[i * count + k];
    ss_rhs(ck, xk, uk, d);
    for (int i = 0; i < kSsN; ++i) dx[i * count + k] = d[i];
  }
}
inline void ss_outputs_batch(size_t count, const double* cache, const double* x, const double* u, double* y) {
  for (size_t k = 0; k < count; ++k) {
    double ck[kSsParams], xk[kSsN], uk[3], yk[kSsNy];
    for (int i = 0; i < kSsParams; ++i) ck[i] = cache[i * count + k];
    for (int i = 0; i < kSsN; ++i) xk[i] = x[i * count + k];
    for (int i = 0; i < 3; ++i) uk[i] = u[i * count + k];
    ss_outputs_fn(ck, xk, uk, yk);
    for (int i = 0; i < kSsNy; ++i) y[i * count + k] = yk[i];
  }
}
inline const double* ss_nan_bounds() {
  static double b[kSsParams];
  for (double& v : b) v = NAN;
  return b;
}
inline const double* ss_zero_defaults() {
  static double d[kSsParams] = {};
  return d;
}
inline const int ss_out_order[] = {2, 2, 2};

inline const isd_model& statespace_model() {
  static const isd_model m = {ISD_MODEL_ABI_VERSION,
                              "statespace",
                              "",
                              kSsN,
                              kSsParams,
                              kSsNy,
                              kSsParams,
                              ss_states,
                              ss_param_names(),
                              ss_outputs,
                              ss_zero_defaults(),
                              ss_nan_bounds(),
                              ss_nan_bounds(),
                              2,
                              ss_out_order,
                              0,
                              ss_prepare,
                              0,
                              nullptr,
                              ss_rhs,
                              ss_outputs_fn,
                              ss_jac_x,
                              ss_jac_u,
                              ss_jac_p,
                              ss_out_jac_x,
                              ss_out_jac_u,
                              ss_linear,
                              ss_rhs_batch,
                              ss_outputs_batch,
                              nullptr,
                              nullptr,
                              nullptr,
                              0,  // one road (ABI 4 input metadata unused)
                              nullptr,
                              nullptr,
                              0,
                              nullptr,
                              0,
                              nullptr,
                              nullptr,
                              nullptr,
                              nullptr,
                              "",
                              0};
  return m;
}

}  // namespace freq_test
