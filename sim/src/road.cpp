// The random road (docs/road.md): road classes, the filtered-white-noise model, its PSD, and the
// held noise every simulation is driven by (the normal variates themselves: normal.cpp).
#include "isd/sim/road.h"

#include "road_step.hpp"

#include <cctype>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace isd::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

double road_class_g0(char road_class) {
  const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(road_class)));
  if (c < 'A' || c > 'H')
    throw std::invalid_argument(std::string("road class must be one of A..H, got '") + road_class + "'");
  // ISO 8608 / GB/T 7031 geometric means: 16e-6 m³ for A, ×4 per class.
  return 16e-6 * std::pow(4.0, c - 'A');
}

double RoadSpec::g0() const { return g0_m3 ? *g0_m3 : road_class_g0(road_class); }
double RoadSpec::pole() const { return 2.0 * kPi * f0_hz; }
double RoadSpec::gain() const { return 2.0 * kPi * n0_per_m * std::sqrt(intensity_scale * g0() * speed_m_per_s); }
double RoadSpec::stationary_variance() const {
  if (white_velocity()) return std::numeric_limits<double>::infinity();  // a random walk
  const double g = gain();
  return g * g / (2.0 * pole());
}
double RoadSpec::kappa() const { return intensity_scale * g0() * n0_per_m * n0_per_m; }
double RoadSpec::displacement_psd_one_sided(double f_hz) const {
  const double a = pole(), g = gain(), w = 2.0 * kPi * f_hz;
  return 2.0 * g * g / (a * a + w * w);
}

void RoadSpec::validate() const {
  auto positive = [](double v, const char* what) {
    if (!(std::isfinite(v) && v > 0))
      throw std::invalid_argument(std::string("road: ") + what + " must be positive and finite, got " +
                                  std::to_string(v));
  };
  if (g0_m3)
    positive(*g0_m3, "g0 (G0, m^3)");
  else
    (void)road_class_g0(road_class);  // throws on a bad class
  positive(speed_m_per_s, "speed (m/s)");
  if (!(std::isfinite(f0_hz) && f0_hz >= 0))  // 0 is the white-velocity road of the H2 literature
    throw std::invalid_argument("road: f0 (lower cut-off, Hz) must be non-negative and finite, got " +
                                std::to_string(f0_hz));
  positive(n0_per_m, "n0 (reference spatial frequency, 1/m)");
  positive(intensity_scale, "intensity scale s");
}

std::vector<double> white_noise(std::size_t n, double dt, std::uint64_t seed) {
  if (!(dt > 0)) throw std::invalid_argument("white_noise: dt must be positive");
  std::vector<double> w(n);
  NormalSource src(seed);
  src.fill(w.data(), n, 1.0 / std::sqrt(dt));
  return w;
}

std::vector<double> road_profile(const RoadSpec& road, std::size_t n, double dt, std::uint64_t seed) {
  road.validate();
  if (!(dt > 0)) throw std::invalid_argument("road_profile: dt must be positive");
  std::vector<double> q(n);
  if (n == 0) return q;
  NormalSource init(seed + detail::kInitialStateStream);
  NormalSource noise(seed);
  const double a = road.pole(), g = road.gain(), wscale = 1.0 / std::sqrt(dt);
  // f0 = 0: q is a random walk with no stationary law; it starts at 0 (only increments matter).
  double qk = road.white_velocity() ? 0.0 : std::sqrt(road.stationary_variance()) * init();
  detail::RoadStages st;
  for (std::size_t k = 0; k < n; ++k) {
    q[k] = qk;
    detail::road_rk4(a, g * (wscale * noise()), dt, qk, st);
    qk = st.q_next;
  }
  return q;
}

}  // namespace isd::sim
