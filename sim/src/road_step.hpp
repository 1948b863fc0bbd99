// Private to isd_sim: the one RK4 step of the road filter that both road_profile() and every
// simulator use, so a simulated q and a road_profile() with the same seed are bit-identical.
#pragma once

#include <cstdint>

namespace isd::sim::detail {

/// The second, independent stream that draws q(0) from its stationary law: keeping it apart from
/// the noise stream lets white_noise(n, dt, seed) be exactly the w_k every simulation uses.
constexpr std::uint64_t kInitialStateStream = 0x9E3779B97F4A7C15ULL;

/// Stage values of RK4 for q̇ = −a q + g w with w held over the step: q at the four stages and
/// q̇ there (what the model sees as u[1] when its dynamics use the road velocity).
struct RoadStages {
  double q[4];
  double qd[4];
  double q_next;
};

inline void road_rk4(double a, double gw, double h, double q, RoadStages& s) {
  s.q[0] = q;
  s.qd[0] = -a * q + gw;
  s.q[1] = q + 0.5 * h * s.qd[0];
  s.qd[1] = -a * s.q[1] + gw;
  s.q[2] = q + 0.5 * h * s.qd[1];
  s.qd[2] = -a * s.q[2] + gw;
  s.q[3] = q + h * s.qd[2];
  s.qd[3] = -a * s.q[3] + gw;
  s.q_next = q + (h / 6.0) * (s.qd[0] + 2.0 * s.qd[1] + 2.0 * s.qd[2] + s.qd[3]);
}

}  // namespace isd::sim::detail
