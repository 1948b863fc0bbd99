// The whole-process baseline of docs/analysis.md "Whole process against a hand-written program":
// what a careful user would write by hand for the series ISD quarter car under the random road,
// without isd. Standalone on purpose (no isd header or library): compiled -O3 -march=native.
//
//   handwritten_series_isd [steps [seed]]   (default 10^7 steps incl. the 5 s transient, seed 1)
//
// Model (networks/series_isd.isd, reference/src/reference.cpp, its default parameters): states
// x1 v1 x2 v2 v_mid, F_s = k1 (x1 − x2), F_d = c (v_mid − v2),
//   m1 v̇1 = −F_s − F_d,   m2 v̇2 = F_s + F_d − k2 (x2 − q),   v̇_mid = v̇1 − F_d / b,
// outputs BA = v̇1, SWS = x1 − x2, DTL = k2 (x2 − q). Road (docs/road.md): q̇ = −2π f0 q + g w,
// g = 2π n0 √(G0 v), class C (G0 = 256e-6 m³), v = 20 m/s, f0 = 0.01 Hz, n0 = 0.1 m⁻¹; w held over
// each RK4 step with variance 1/dt, drawn from std::mt19937_64 through std::normal_distribution;
// q(0) from its stationary law. RK4 of the six states (q included) at dt = 1 ms; the RMS of each
// output over the steps after the 5 s transient. Prints one line: BA SWS DTL.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double m1 = 320, m2 = 45, k2 = 190000, k1 = 17706, b = 298.64, c = 1297;
constexpr double G0 = 256e-6, v = 20, f0 = 0.01, n0 = 0.1, dt = 1e-3, transient_s = 5;

struct State {
  double x1, v1, x2, v2, vm, q;
};

/// ż for the held noise gw = g·w.
inline State rhs(const State& z, double a, double gw) {
  const double Fs = k1 * (z.x1 - z.x2), Fd = c * (z.vm - z.v2);
  const double a1 = -(Fs + Fd) / m1;
  return {z.v1, a1, z.v2, (Fs + Fd - k2 * (z.x2 - z.q)) / m2, a1 - Fd / b, -a * z.q + gw};
}

inline State axpy(const State& z, double h, const State& k) {
  return {z.x1 + h * k.x1, z.v1 + h * k.v1, z.x2 + h * k.x2, z.v2 + h * k.v2, z.vm + h * k.vm, z.q + h * k.q};
}

}  // namespace

int main(int argc, char** argv) {
  const std::uint64_t steps = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 10'000'000ULL;
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
  const auto transient = static_cast<std::uint64_t>(transient_s / dt + 0.5);
  if (steps <= transient) {
    std::fprintf(stderr, "need more than %llu steps (the transient)\n", static_cast<unsigned long long>(transient));
    return 2;
  }
  const double a = 2 * kPi * f0, g = 2 * kPi * n0 * std::sqrt(G0 * v);
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  State z{0, 0, 0, 0, 0, std::sqrt(g * g / (2 * a)) * normal(engine)};
  const double wscale = g / std::sqrt(dt), h2 = 0.5 * dt, h6 = dt / 6;
  double s_ba = 0, s_sws = 0, s_dtl = 0;
  for (std::uint64_t i = 0; i < steps; ++i) {
    const double gw = wscale * normal(engine);
    const State ka = rhs(z, a, gw);
    if (i >= transient) {
      s_ba += ka.v1 * ka.v1;  // BA = v̇1 at the start of the step
      const double sws = z.x1 - z.x2, dtl = k2 * (z.x2 - z.q);
      s_sws += sws * sws;
      s_dtl += dtl * dtl;
    }
    const State kb = rhs(axpy(z, h2, ka), a, gw);
    const State kc = rhs(axpy(z, h2, kb), a, gw);
    const State kd = rhs(axpy(z, dt, kc), a, gw);
    z = {z.x1 + h6 * (ka.x1 + 2 * kb.x1 + 2 * kc.x1 + kd.x1), z.v1 + h6 * (ka.v1 + 2 * kb.v1 + 2 * kc.v1 + kd.v1),
         z.x2 + h6 * (ka.x2 + 2 * kb.x2 + 2 * kc.x2 + kd.x2), z.v2 + h6 * (ka.v2 + 2 * kb.v2 + 2 * kc.v2 + kd.v2),
         z.vm + h6 * (ka.vm + 2 * kb.vm + 2 * kc.vm + kd.vm), z.q + h6 * (ka.q + 2 * kb.q + 2 * kc.q + kd.q)};
  }
  const double n = static_cast<double>(steps - transient);
  std::printf("%.6g %.6g %.6g\n", std::sqrt(s_ba / n), std::sqrt(s_sws / n), std::sqrt(s_dtl / n));
  return 0;
}
