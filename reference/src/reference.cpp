// Hand-written reference models of the seed paper's quarter cars (see reference.h for the
// conventions). They fill every field of isd_model exactly as the symbolic pipeline would, so that
// generated code can be checked against them and the analyses can be tested and benchmarked
// without GiNaC. The hot-path kernels are written once with a stride S: the scalar forms use S = 1,
// the batched (structure-of-arrays) forms S = count, so both evaluate the very same arithmetic.
#include "isd/reference/reference.h"

#include <cmath>
#include <cstring>
#include <limits>

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool all_finite(const double* p, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(p[i])) return false;
  return true;
}

void zero(double* J, int n) { std::memset(J, 0, sizeof(double) * static_cast<size_t>(n)); }

// ------------------------------------------------------------------------------------------------
// The fused road kernels (isd_model::simulate_road / simulate_road_batch), written once for the
// three models over their stride kernels: the RK4 loop of the generic simulator with the rhs
// inlined (template arguments, not pointers). Same statement order as sim/src/road_step.hpp.
// ------------------------------------------------------------------------------------------------
using StrideKernel = void (*)(const double* __restrict, size_t, const double* __restrict, const double* __restrict,
                              double* __restrict);
constexpr int NY = 3;

template <int NS, int NC, StrideKernel RHS, StrideKernel OUT>
struct RoadKernel {
  /// One RK4 step of member state xv (local) with cache c (local, stride 1); road stages in q / qd.
  static inline void step(const double* __restrict c, double* __restrict xv, const double (&us)[4][3], double h) {
    double k1[NS], k2[NS], k3[NS], k4[NS], xt[NS];
    const double h2 = 0.5 * h, h6 = h / 6.0;
    RHS(c, 1, xv, us[0], k1);
    for (int j = 0; j < NS; ++j) xt[j] = xv[j] + h2 * k1[j];
    RHS(c, 1, xt, us[1], k2);
    for (int j = 0; j < NS; ++j) xt[j] = xv[j] + h2 * k2[j];
    RHS(c, 1, xt, us[2], k3);
    for (int j = 0; j < NS; ++j) xt[j] = xv[j] + h * k3[j];
    RHS(c, 1, xt, us[3], k4);
    for (int j = 0; j < NS; ++j) xv[j] += h6 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
  }
  /// The road's stages for one step (road_rk4) as the model inputs u = (q, q̇, 0); returns q_next.
  static inline double road(double q, double gw, double a, double h, double (&us)[4][3]) {
    const double h2 = 0.5 * h, h6 = h / 6.0;
    const double q1 = q, qd1 = -a * q1 + gw;
    const double q2 = q + h2 * qd1, qd2 = -a * q2 + gw;
    const double q3 = q + h2 * qd2, qd3 = -a * q3 + gw;
    const double q4 = q + h * qd3, qd4 = -a * q4 + gw;
    us[0][0] = q1, us[0][1] = qd1, us[1][0] = q2, us[1][1] = qd2;
    us[2][0] = q3, us[2][1] = qd3, us[3][0] = q4, us[3][1] = qd4;
    us[0][2] = us[1][2] = us[2][2] = us[3][2] = 0.0;
    return q + h6 * (qd1 + 2.0 * qd2 + 2.0 * qd3 + qd4);
  }

  template <bool Record>
  static size_t scalar_t(const double* __restrict cache, double* __restrict z, const double* __restrict w, size_t steps,
                         double h, double a, double g, double blowup, double* __restrict sum_y,
                         double* __restrict sum_y2) {
    double c[NC], x[NS], sy[NY] = {}, sy2[NY] = {};
    for (int k = 0; k < NC; ++k) c[k] = cache[k];
    for (int j = 0; j < NS; ++j) x[j] = z[j];
    double q = z[NS];
    if (Record)
      for (int o = 0; o < NY; ++o) sy[o] = sum_y[o], sy2[o] = sum_y2[o];
    size_t i = 0;
    for (; i < steps; ++i) {
      double us[4][3];
      const double q_next = road(q, g * w[i], a, h, us);
      if (Record) {
        double y[NY];
        OUT(c, 1, x, us[0], y);
        for (int o = 0; o < NY; ++o) sy[o] += y[o], sy2[o] += y[o] * y[o];
      }
      step(c, x, us, h);
      bool bad = false;
      for (int j = 0; j < NS; ++j) bad |= !(std::fabs(x[j]) <= blowup);
      q = q_next;
      if (bad || !(std::fabs(q) <= blowup)) break;
    }
    for (int j = 0; j < NS; ++j) z[j] = x[j];
    z[NS] = q;
    if (Record)
      for (int o = 0; o < NY; ++o) sum_y[o] = sy[o], sum_y2[o] = sy2[o];
    return i;
  }
  static size_t scalar(const double* cache, double* z, const double* w, size_t steps, double h, double a, double g,
                       double blowup, double* sum_y, double* sum_y2) {
    if (sum_y != nullptr && sum_y2 != nullptr)
      return scalar_t<true>(cache, z, w, steps, h, a, g, blowup, sum_y, sum_y2);
    return scalar_t<false>(cache, z, w, steps, h, a, g, blowup, nullptr, nullptr);
  }

  // Members innermost (SoA rows, vectorised), one step at a time. A dead member's row is kept
  // (a blend, not a branch, so the loop still vectorises); one that leaves the bounds is found
  // after the step, outside the vector loop, which is rare.
  template <bool Record>
  static size_t batch_t(size_t count, const double* __restrict cache, double* __restrict x, double* __restrict qp,
                        const double* __restrict w, size_t steps, double h, double a, double g, double blowup,
                        unsigned char* __restrict alive, size_t* __restrict fail_step, double* __restrict sum_y,
                        double* __restrict sum_y2) {
    double q = *qp;
    for (size_t s = 0; s < steps; ++s) {
      double us[4][3];
      const double q_next = road(q, g * w[s], a, h, us);
      int bad = 0;
#if defined(__clang__)
#pragma clang loop vectorize(assume_safety)
#elif defined(__GNUC__)
#pragma GCC ivdep
#endif
      for (size_t i = 0; i < count; ++i) {
        const bool on = alive[i] != 0;
        double c[NC], xi[NS];
        for (int k = 0; k < NC; ++k) c[k] = cache[static_cast<size_t>(k) * count + i];
        for (int j = 0; j < NS; ++j) xi[j] = x[static_cast<size_t>(j) * count + i];
        if (Record) {
          double y[NY];
          OUT(c, 1, xi, us[0], y);
          for (int o = 0; o < NY; ++o) {
            double& s1 = sum_y[static_cast<size_t>(o) * count + i];
            double& s2 = sum_y2[static_cast<size_t>(o) * count + i];
            s1 = on ? s1 + y[o] : s1;
            s2 = on ? s2 + y[o] * y[o] : s2;
          }
        }
        double xn[NS];
        for (int j = 0; j < NS; ++j) xn[j] = xi[j];
        step(c, xn, us, h);
        int out = 0;
        for (int j = 0; j < NS; ++j) {
          out |= !(std::fabs(xn[j]) <= blowup);
          x[static_cast<size_t>(j) * count + i] = on ? xn[j] : xi[j];
        }
        bad |= out & static_cast<int>(on);
      }
      if (bad)
        for (size_t i = 0; i < count; ++i) {
          if (!alive[i]) continue;
          bool out = false;
          for (int j = 0; j < NS; ++j) out |= !(std::fabs(x[static_cast<size_t>(j) * count + i]) <= blowup);
          if (out) alive[i] = 0, fail_step[i] = s;
        }
      q = q_next;
      if (!(std::fabs(q) <= blowup)) {
        *qp = q;
        return s;
      }
    }
    *qp = q;
    return steps;
  }
  static size_t batch(size_t count, const double* cache, double* x, double* q, const double* w, size_t steps, double h,
                      double a, double g, double blowup, unsigned char* alive, size_t* fail_step, double* sum_y,
                      double* sum_y2) {
    if (sum_y != nullptr && sum_y2 != nullptr)
      return batch_t<true>(count, cache, x, q, w, steps, h, a, g, blowup, alive, fail_step, sum_y, sum_y2);
    return batch_t<false>(count, cache, x, q, w, steps, h, a, g, blowup, alive, fail_step, nullptr, nullptr);
  }
};

// ------------------------------------------------------------------------------------------------
// passive: m1 ẍ1 = −F_s − F_d,  m2 ẍ2 = F_s + F_d − F_t,
//   x = x1 − x2, F_s = k1 x + eps k3 x³, F_d = c (v1 − v2), F_t = k2 (x2 − q).
// ------------------------------------------------------------------------------------------------
namespace passive {
enum P { m1, m2, k2, k1, c, eps, k3, NP };
enum C { im1, im2, ck2, ck1, cc, ek3, NC };  // cache: 1/m1, 1/m2, k2, k1, c, eps·k3
const char* const states[] = {"x_sprung", "v_sprung", "x_unsprung", "v_unsprung"};
const char* const params[] = {"m1", "m2", "k2", "k1", "c", "eps", "k3"};
const char* const outputs[] = {"BA", "SWS", "DTL"};
const double defaults[] = {320, 45, 190000, 20000, 1500, 0, 0};
const double lo[] = {kNaN, kNaN, kNaN, 0, 0, kNaN, kNaN};
const double hi[] = {kNaN, kNaN, kNaN, 30000, 3000, kNaN, kNaN};
const int out_order[] = {-1, -1, 0};
const char* const reasons[] = {"sprung mass m1 must be positive", "unsprung mass m2 must be positive",
                               "every parameter must be finite"};
constexpr int NS = 4;

int prepare(const double* p, double* cache) {
  if (!all_finite(p, NP)) return 3;
  if (!(p[m1] > 0)) return 1;
  if (!(p[m2] > 0)) return 2;
  cache[im1] = 1.0 / p[m1];
  cache[im2] = 1.0 / p[m2];
  cache[ck2] = p[k2];
  cache[ck1] = p[k1];
  cache[cc] = p[c];
  cache[ek3] = p[eps] * p[k3];
  return 0;
}

inline void rhs_k(const double* __restrict k, size_t s, const double* __restrict x, const double* __restrict u,
                  double* __restrict f) {
  const double d = x[0 * s] - x[2 * s], v = x[1 * s] - x[3 * s];
  const double Fsd = d * (k[ck1 * s] + k[ek3 * s] * d * d) + k[cc * s] * v;
  const double Ft = k[ck2 * s] * (x[2 * s] - u[0]);
  f[0 * s] = x[1 * s];
  f[1 * s] = -Fsd * k[im1 * s];
  f[2 * s] = x[3 * s];
  f[3 * s] = (Fsd - Ft) * k[im2 * s];
}
inline void out_k(const double* __restrict k, size_t s, const double* __restrict x, const double* __restrict u,
                  double* __restrict y) {
  const double d = x[0 * s] - x[2 * s], v = x[1 * s] - x[3 * s];
  y[0 * s] = -(d * (k[ck1 * s] + k[ek3 * s] * d * d) + k[cc * s] * v) * k[im1 * s];
  y[1 * s] = d;
  y[2 * s] = k[ck2 * s] * (x[2 * s] - u[0]);
}

void rhs(const double* k, const double* x, const double* u, double* f) { rhs_k(k, 1, x, u, f); }
void outs(const double* k, const double* x, const double* u, double* y) { out_k(k, 1, x, u, y); }
void rhs_batch(size_t n, const double* k, const double* x, const double* u, double* f) {
  for (size_t i = 0; i < n; ++i) rhs_k(k + i, n, x + i, u + i, f + i);
}
void outs_batch(size_t n, const double* k, const double* x, const double* u, double* y) {
  for (size_t i = 0; i < n; ++i) out_k(k + i, n, x + i, u + i, y + i);
}

void jac_x(const double*, const double* k, const double* x, const double*, double* J) {
  zero(J, NS * NS);
  const double d = x[0] - x[2];
  const double ks = k[ck1] + 3.0 * k[ek3] * d * d;  // dF_s/dx
  J[0 * NS + 1] = 1;
  J[2 * NS + 3] = 1;
  J[1 * NS + 0] = -ks * k[im1], J[1 * NS + 1] = -k[cc] * k[im1], J[1 * NS + 2] = ks * k[im1],
             J[1 * NS + 3] = k[cc] * k[im1];
  J[3 * NS + 0] = ks * k[im2], J[3 * NS + 1] = k[cc] * k[im2], J[3 * NS + 2] = -(ks + k[ck2]) * k[im2],
             J[3 * NS + 3] = -k[cc] * k[im2];
}
void jac_u(const double*, const double* k, const double*, const double*, double* J) {
  zero(J, NS * 3);
  J[3 * 3 + 0] = k[ck2] * k[im2];
}
// ∂a/∂p = M⁻¹ (∂r/∂p − (∂M/∂p) a) with M = diag(m1, m2), r = [−F_s − F_d, F_s + F_d − F_t].
void jac_p(const double* p, const double* k, const double* x, const double* u, double* J) {
  zero(J, NS * NP);
  const double d = x[0] - x[2], v = x[1] - x[3], d3 = d * d * d;
  double f[NS];
  rhs(k, x, u, f);
  J[1 * NP + m1] = -f[1] * k[im1];
  J[1 * NP + k1] = -d * k[im1];
  J[1 * NP + c] = -v * k[im1];
  J[1 * NP + eps] = -p[k3] * d3 * k[im1];
  J[1 * NP + k3] = -p[eps] * d3 * k[im1];
  J[3 * NP + m2] = -f[3] * k[im2];
  J[3 * NP + k2] = -(x[2] - u[0]) * k[im2];
  J[3 * NP + k1] = d * k[im2];
  J[3 * NP + c] = v * k[im2];
  J[3 * NP + eps] = p[k3] * d3 * k[im2];
  J[3 * NP + k3] = p[eps] * d3 * k[im2];
}
void out_jac_x(const double* p, const double* k, const double* x, const double* u, double* J) {
  double Jf[NS * NS];
  jac_x(p, k, x, u, Jf);
  zero(J, 3 * NS);
  for (int j = 0; j < NS; ++j) J[0 * NS + j] = Jf[1 * NS + j];  // BA = ẍ1
  J[1 * NS + 0] = 1, J[1 * NS + 2] = -1;                        // SWS = x1 − x2
  J[2 * NS + 2] = k[ck2];                                       // DTL = k2 (x2 − q)
}
void out_jac_u(const double*, const double* k, const double*, const double*, double* J) {
  zero(J, 3 * 3);
  J[2 * 3 + 0] = -k[ck2];
}
void linear(const double* p, const double* k, double* A, double* B, double* C, double* D) {
  const double x0[NS] = {}, u0[3] = {};
  jac_x(p, k, x0, u0, A);
  jac_u(p, k, x0, u0, B);
  out_jac_x(p, k, x0, u0, C);
  out_jac_u(p, k, x0, u0, D);
}

const isd_model model = {ISD_MODEL_ABI_VERSION,
                         "passive",
                         "",
                         NS,
                         NP,
                         3,
                         NC,
                         states,
                         params,
                         outputs,
                         defaults,
                         lo,
                         hi,
                         0,
                         out_order,
                         1,
                         prepare,
                         3,
                         reasons,
                         rhs,
                         outs,
                         jac_x,
                         jac_u,
                         jac_p,
                         out_jac_x,
                         out_jac_u,
                         linear,
                         rhs_batch,
                         outs_batch,
                         RoadKernel<NS, NC, rhs_k, out_k>::scalar,
                         RoadKernel<NS, NC, rhs_k, out_k>::batch,
                         nullptr,  // linear_p: not hand-written (the covariance gradient needs the generated model)
                         0,        // n_roads = 0: one road (ABI 4 input metadata unused)
                         nullptr,
                         nullptr,
                         0,
                         nullptr,
                         0,
                         nullptr,
                         nullptr,
                         nullptr,
                         nullptr,
                         ISD_COMPILED_TARGET,
                         0};  // batch_lanes: members innermost, not blocks
}  // namespace passive

// ------------------------------------------------------------------------------------------------
// parallel_isd: the inerter b acts between the two masses, F_b = b (ẍ1 − ẍ2), so
//   (m1 + b) ẍ1 − b ẍ2 = −F_s − F_d = r1,   −b ẍ1 + (m2 + b) ẍ2 = F_s + F_d − F_t = r2.
// M = [[m1+b, −b], [−b, m2+b]], det M = m1 m2 + b (m1 + m2), M⁻¹ = [[m2+b, b], [b, m1+b]] / det.
// prepare() keeps M⁻¹ (three numbers) so the right-hand side is two dot products.
// ------------------------------------------------------------------------------------------------
namespace parallel {
enum P { m1, m2, k2, k1, b, c, eps, k3, NP };
enum C { ck2, ck1, cc, ek3, i11, i12, i22, NC };
const char* const states[] = {"x_sprung", "v_sprung", "x_unsprung", "v_unsprung"};
const char* const params[] = {"m1", "m2", "k2", "k1", "b", "c", "eps", "k3"};
const char* const outputs[] = {"BA", "SWS", "DTL"};
const double defaults[] = {320, 45, 190000, 13005, 2.75, 1240, 0, 0};
const double lo[] = {kNaN, kNaN, kNaN, 0, 0, 0, 0, 0};
const double hi[] = {kNaN, kNaN, kNaN, 30000, 300, 3000, 1, 300};
// With b ≠ 0 the body acceleration feels the tyre force (through M⁻¹₁₂), hence the road q directly.
const int out_order[] = {0, -1, 0};
const char* const reasons[] = {
    "sprung mass m1 must be positive", "unsprung mass m2 must be positive", "every parameter must be finite",
    "inertance matrix [[m1+b, -b], [-b, m2+b]] is not positive definite (m1+b <= 0 or m1*m2 + b*(m1+m2) <= 0)"};
constexpr int NS = 4;

int prepare(const double* p, double* cache) {
  if (!all_finite(p, NP)) return 3;
  if (!(p[m1] > 0)) return 1;
  if (!(p[m2] > 0)) return 2;
  const double det = p[m1] * p[m2] + p[b] * (p[m1] + p[m2]);
  if (!(p[m1] + p[b] > 0) || !(det > 0)) return 4;
  cache[ck2] = p[k2];
  cache[ck1] = p[k1];
  cache[cc] = p[c];
  cache[ek3] = p[eps] * p[k3];
  cache[i11] = (p[m2] + p[b]) / det;
  cache[i12] = p[b] / det;
  cache[i22] = (p[m1] + p[b]) / det;
  return 0;
}

inline void rhs_k(const double* __restrict k, size_t s, const double* __restrict x, const double* __restrict u,
                  double* __restrict f) {
  const double d = x[0 * s] - x[2 * s], v = x[1 * s] - x[3 * s];
  const double Fsd = d * (k[ck1 * s] + k[ek3 * s] * d * d) + k[cc * s] * v;
  const double r1 = -Fsd, r2 = Fsd - k[ck2 * s] * (x[2 * s] - u[0]);
  f[0 * s] = x[1 * s];
  f[1 * s] = k[i11 * s] * r1 + k[i12 * s] * r2;
  f[2 * s] = x[3 * s];
  f[3 * s] = k[i12 * s] * r1 + k[i22 * s] * r2;
}
inline void out_k(const double* __restrict k, size_t s, const double* __restrict x, const double* __restrict u,
                  double* __restrict y) {
  const double d = x[0 * s] - x[2 * s], v = x[1 * s] - x[3 * s];
  const double Fsd = d * (k[ck1 * s] + k[ek3 * s] * d * d) + k[cc * s] * v;
  const double Ft = k[ck2 * s] * (x[2 * s] - u[0]);
  y[0 * s] = k[i11 * s] * (-Fsd) + k[i12 * s] * (Fsd - Ft);
  y[1 * s] = d;
  y[2 * s] = Ft;
}

void rhs(const double* k, const double* x, const double* u, double* f) { rhs_k(k, 1, x, u, f); }
void outs(const double* k, const double* x, const double* u, double* y) { out_k(k, 1, x, u, y); }
void rhs_batch(size_t n, const double* k, const double* x, const double* u, double* f) {
  for (size_t i = 0; i < n; ++i) rhs_k(k + i, n, x + i, u + i, f + i);
}
void outs_batch(size_t n, const double* k, const double* x, const double* u, double* y) {
  for (size_t i = 0; i < n; ++i) out_k(k + i, n, x + i, u + i, y + i);
}

// ∂r/∂x rows (x1, v1, x2, v2): r1: [−ks, −c, ks, c], r2: [ks, c, −ks − k2, −c]; ∂a/∂x = M⁻¹ ∂r/∂x.
void jac_x(const double*, const double* k, const double* x, const double*, double* J) {
  zero(J, NS * NS);
  const double d = x[0] - x[2];
  const double ks = k[ck1] + 3.0 * k[ek3] * d * d;
  const double r1[NS] = {-ks, -k[cc], ks, k[cc]};
  const double r2[NS] = {ks, k[cc], -ks - k[ck2], -k[cc]};
  J[0 * NS + 1] = 1;
  J[2 * NS + 3] = 1;
  for (int j = 0; j < NS; ++j) {
    J[1 * NS + j] = k[i11] * r1[j] + k[i12] * r2[j];
    J[3 * NS + j] = k[i12] * r1[j] + k[i22] * r2[j];
  }
}
void jac_u(const double*, const double* k, const double*, const double*, double* J) {
  zero(J, NS * 3);
  J[1 * 3 + 0] = k[i12] * k[ck2];  // ∂r2/∂q = k2
  J[3 * 3 + 0] = k[i22] * k[ck2];
}
// ∂a/∂p = M⁻¹ (∂r/∂p − (∂M/∂p) a); ∂M/∂m1 = e1e1ᵀ, ∂M/∂m2 = e2e2ᵀ, ∂M/∂b = [[1, −1], [−1, 1]].
void jac_p(const double* p, const double* k, const double* x, const double* u, double* J) {
  zero(J, NS * NP);
  const double d = x[0] - x[2], v = x[1] - x[3], d3 = d * d * d;
  double f[NS];
  rhs(k, x, u, f);
  const double a1 = f[1], a2 = f[3];
  double dr1[NP] = {}, dr2[NP] = {};  // ∂r/∂p − (∂M/∂p) a
  dr1[m1] = -a1;
  dr2[m2] = -a2;
  dr1[b] = -(a1 - a2), dr2[b] = -(a2 - a1);
  dr2[k2] = -(x[2] - u[0]);
  dr1[k1] = -d, dr2[k1] = d;
  dr1[c] = -v, dr2[c] = v;
  dr1[eps] = -p[k3] * d3, dr2[eps] = p[k3] * d3;
  dr1[k3] = -p[eps] * d3, dr2[k3] = p[eps] * d3;
  for (int j = 0; j < NP; ++j) {
    J[1 * NP + j] = k[i11] * dr1[j] + k[i12] * dr2[j];
    J[3 * NP + j] = k[i12] * dr1[j] + k[i22] * dr2[j];
  }
}
void out_jac_x(const double* p, const double* k, const double* x, const double* u, double* J) {
  double Jf[NS * NS];
  jac_x(p, k, x, u, Jf);
  zero(J, 3 * NS);
  for (int j = 0; j < NS; ++j) J[0 * NS + j] = Jf[1 * NS + j];
  J[1 * NS + 0] = 1, J[1 * NS + 2] = -1;
  J[2 * NS + 2] = k[ck2];
}
void out_jac_u(const double*, const double* k, const double*, const double*, double* J) {
  zero(J, 3 * 3);
  J[0 * 3 + 0] = k[i12] * k[ck2];
  J[2 * 3 + 0] = -k[ck2];
}
void linear(const double* p, const double* k, double* A, double* B, double* C, double* D) {
  const double x0[NS] = {}, u0[3] = {};
  jac_x(p, k, x0, u0, A);
  jac_u(p, k, x0, u0, B);
  out_jac_x(p, k, x0, u0, C);
  out_jac_u(p, k, x0, u0, D);
}

const isd_model model = {ISD_MODEL_ABI_VERSION,
                         "parallel_isd",
                         "",
                         NS,
                         NP,
                         3,
                         NC,
                         states,
                         params,
                         outputs,
                         defaults,
                         lo,
                         hi,
                         0,
                         out_order,
                         1,
                         prepare,
                         4,
                         reasons,
                         rhs,
                         outs,
                         jac_x,
                         jac_u,
                         jac_p,
                         out_jac_x,
                         out_jac_u,
                         linear,
                         rhs_batch,
                         outs_batch,
                         RoadKernel<NS, NC, rhs_k, out_k>::scalar,
                         RoadKernel<NS, NC, rhs_k, out_k>::batch,
                         nullptr,  // linear_p: not hand-written (the covariance gradient needs the generated model)
                         0,        // n_roads = 0: one road (ABI 4 input metadata unused)
                         nullptr,
                         nullptr,
                         0,
                         nullptr,
                         0,
                         nullptr,
                         nullptr,
                         nullptr,
                         nullptr,
                         ISD_COMPILED_TARGET,
                         0};  // batch_lanes: members innermost, not blocks
}  // namespace parallel

// ------------------------------------------------------------------------------------------------
// series_isd: inerter b between sprung and the massless node mid, damper c between mid and unsprung.
// F_b = b (ẍ1 − ẍ_mid) acts on sprung as −F_b and on mid as +F_b; F_d = c (v_mid − v2) acts on mid as
// −F_d and on unsprung as +F_d. The node equations
//   m1 ẍ1 = −F_s − b (ẍ1 − ẍ_mid)
//   m2 ẍ2 =  F_s + c (v_mid − v2) − k2 (x2 − q)
//   0     =  b (ẍ1 − ẍ_mid) − c (v_mid − v2)
// are M a = r with a = [ẍ1, ẍ2, ẍ_mid], M = [[m1+b, 0, −b], [0, m2, 0], [−b, 0, b]],
// r = [−F_s, F_s + F_d − F_t, −F_d], det M = m1 m2 b. Adding rows 1 and 3 gives m1 ẍ1 = −F_s − F_d,
// row 3 then ẍ_mid = ẍ1 − F_d / b, row 2 ẍ2 = (F_s + F_d − F_t) / m2. x_mid itself is cyclic (no
// force depends on it), so the states are x1 v1 x2 v2 v_mid. b = 0 makes M singular: refused.
// ------------------------------------------------------------------------------------------------
namespace series {
enum P { m1, m2, k2, k1, b, c, eps, k3, NP };
enum C { im1, im2, ib, ck2, ck1, cc, ek3, NC };
const char* const states[] = {"x_sprung", "v_sprung", "x_unsprung", "v_unsprung", "v_mid"};
const char* const params[] = {"m1", "m2", "k2", "k1", "b", "c", "eps", "k3"};
const char* const outputs[] = {"BA", "SWS", "DTL"};
const double defaults[] = {320, 45, 190000, 17706, 298.64, 1297, 0, 0};
const double lo[] = {kNaN, kNaN, kNaN, 0, 0, 0, 0, 0};
const double hi[] = {kNaN, kNaN, kNaN, 30000, 300, 3000, 1, 300};
const int out_order[] = {-1, -1, 0};
const char* const reasons[] = {
    "sprung mass m1 must be positive", "unsprung mass m2 must be positive", "every parameter must be finite",
    "inertance matrix is singular: det = m1*m2*b = 0 (with b = 0 the massless node between inerter and damper "
    "has no equation of motion)"};
constexpr int NS = 5;

int prepare(const double* p, double* cache) {
  if (!all_finite(p, NP)) return 3;
  if (!(p[m1] > 0)) return 1;
  if (!(p[m2] > 0)) return 2;
  if (p[b] == 0) return 4;
  cache[im1] = 1.0 / p[m1];
  cache[im2] = 1.0 / p[m2];
  cache[ib] = 1.0 / p[b];
  cache[ck2] = p[k2];
  cache[ck1] = p[k1];
  cache[cc] = p[c];
  cache[ek3] = p[eps] * p[k3];
  return 0;
}

inline void rhs_k(const double* __restrict k, size_t s, const double* __restrict x, const double* __restrict u,
                  double* __restrict f) {
  const double d = x[0 * s] - x[2 * s];
  const double Fs = d * (k[ck1 * s] + k[ek3 * s] * d * d);
  const double Fd = k[cc * s] * (x[4 * s] - x[3 * s]);
  const double a1 = -(Fs + Fd) * k[im1 * s];
  f[0 * s] = x[1 * s];
  f[1 * s] = a1;
  f[2 * s] = x[3 * s];
  f[3 * s] = (Fs + Fd - k[ck2 * s] * (x[2 * s] - u[0])) * k[im2 * s];
  f[4 * s] = a1 - Fd * k[ib * s];
}
inline void out_k(const double* __restrict k, size_t s, const double* __restrict x, const double* __restrict u,
                  double* __restrict y) {
  const double d = x[0 * s] - x[2 * s];
  const double Fs = d * (k[ck1 * s] + k[ek3 * s] * d * d);
  const double Fd = k[cc * s] * (x[4 * s] - x[3 * s]);
  y[0 * s] = -(Fs + Fd) * k[im1 * s];
  y[1 * s] = d;
  y[2 * s] = k[ck2 * s] * (x[2 * s] - u[0]);
}

void rhs(const double* k, const double* x, const double* u, double* f) { rhs_k(k, 1, x, u, f); }
void outs(const double* k, const double* x, const double* u, double* y) { out_k(k, 1, x, u, y); }
void rhs_batch(size_t n, const double* k, const double* x, const double* u, double* f) {
  for (size_t i = 0; i < n; ++i) rhs_k(k + i, n, x + i, u + i, f + i);
}
void outs_batch(size_t n, const double* k, const double* x, const double* u, double* y) {
  for (size_t i = 0; i < n; ++i) out_k(k + i, n, x + i, u + i, y + i);
}

void jac_x(const double*, const double* k, const double* x, const double*, double* J) {
  zero(J, NS * NS);
  const double d = x[0] - x[2];
  const double ks = k[ck1] + 3.0 * k[ek3] * d * d;
  const double c1 = k[cc] * k[im1], c2 = k[cc] * k[im2], cb = k[cc] * k[ib];
  J[0 * NS + 1] = 1;
  J[2 * NS + 3] = 1;
  // ẍ1 = −(F_s + F_d)/m1
  J[1 * NS + 0] = -ks * k[im1], J[1 * NS + 2] = ks * k[im1], J[1 * NS + 3] = c1, J[1 * NS + 4] = -c1;
  // ẍ2 = (F_s + F_d − F_t)/m2
  J[3 * NS + 0] = ks * k[im2], J[3 * NS + 2] = -(ks + k[ck2]) * k[im2], J[3 * NS + 3] = -c2, J[3 * NS + 4] = c2;
  // ẍ_mid = ẍ1 − F_d/b
  J[4 * NS + 0] = -ks * k[im1], J[4 * NS + 2] = ks * k[im1], J[4 * NS + 3] = c1 + cb, J[4 * NS + 4] = -c1 - cb;
}
void jac_u(const double*, const double* k, const double*, const double*, double* J) {
  zero(J, NS * 3);
  J[3 * 3 + 0] = k[ck2] * k[im2];
}
void jac_p(const double* p, const double* k, const double* x, const double* u, double* J) {
  zero(J, NS * NP);
  const double d = x[0] - x[2], dv = x[4] - x[3], d3 = d * d * d;
  const double Fd = k[cc] * dv;
  double f[NS];
  rhs(k, x, u, f);
  const int a1_rows[] = {1, 4};  // ẍ1 and the ẍ1 part of ẍ_mid
  for (int row : a1_rows) {
    J[row * NP + m1] = -f[1] * k[im1];
    J[row * NP + k1] = -d * k[im1];
    J[row * NP + c] = -dv * k[im1];
    J[row * NP + eps] = -p[k3] * d3 * k[im1];
    J[row * NP + k3] = -p[eps] * d3 * k[im1];
  }
  J[4 * NP + b] = Fd * k[ib] * k[ib];
  J[4 * NP + c] -= dv * k[ib];
  J[3 * NP + m2] = -f[3] * k[im2];
  J[3 * NP + k2] = -(x[2] - u[0]) * k[im2];
  J[3 * NP + k1] = d * k[im2];
  J[3 * NP + c] = dv * k[im2];
  J[3 * NP + eps] = p[k3] * d3 * k[im2];
  J[3 * NP + k3] = p[eps] * d3 * k[im2];
}
void out_jac_x(const double* p, const double* k, const double* x, const double* u, double* J) {
  double Jf[NS * NS];
  jac_x(p, k, x, u, Jf);
  zero(J, 3 * NS);
  for (int j = 0; j < NS; ++j) J[0 * NS + j] = Jf[1 * NS + j];
  J[1 * NS + 0] = 1, J[1 * NS + 2] = -1;
  J[2 * NS + 2] = k[ck2];
}
void out_jac_u(const double*, const double* k, const double*, const double*, double* J) {
  zero(J, 3 * 3);
  J[2 * 3 + 0] = -k[ck2];
}
void linear(const double* p, const double* k, double* A, double* B, double* C, double* D) {
  const double x0[NS] = {}, u0[3] = {};
  jac_x(p, k, x0, u0, A);
  jac_u(p, k, x0, u0, B);
  out_jac_x(p, k, x0, u0, C);
  out_jac_u(p, k, x0, u0, D);
}

const isd_model model = {ISD_MODEL_ABI_VERSION,
                         "series_isd",
                         "",
                         NS,
                         NP,
                         3,
                         NC,
                         states,
                         params,
                         outputs,
                         defaults,
                         lo,
                         hi,
                         0,
                         out_order,
                         1,
                         prepare,
                         4,
                         reasons,
                         rhs,
                         outs,
                         jac_x,
                         jac_u,
                         jac_p,
                         out_jac_x,
                         out_jac_u,
                         linear,
                         rhs_batch,
                         outs_batch,
                         RoadKernel<NS, NC, rhs_k, out_k>::scalar,
                         RoadKernel<NS, NC, rhs_k, out_k>::batch,
                         nullptr,  // linear_p: not hand-written (the covariance gradient needs the generated model)
                         0,        // n_roads = 0: one road (ABI 4 input metadata unused)
                         nullptr,
                         nullptr,
                         0,
                         nullptr,
                         0,
                         nullptr,
                         nullptr,
                         nullptr,
                         nullptr,
                         ISD_COMPILED_TARGET,
                         0};  // batch_lanes: members innermost, not blocks
}  // namespace series

}  // namespace

extern "C" const isd_model* isd_reference_model(const char* name) {
  if (name == nullptr) return nullptr;
  if (std::strcmp(name, "passive") == 0) return &passive::model;
  if (std::strcmp(name, "parallel_isd") == 0) return &parallel::model;
  if (std::strcmp(name, "series_isd") == 0) return &series::model;
  return nullptr;
}
