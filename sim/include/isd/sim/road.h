// isd/sim/road.h — the random road of ../../../../../docs/road.md (GB/T 7031 / ISO 8608).
//
//   q̇(t) = −2π f0 q(t) + 2π n0 √(s·G0·v) w(t),   E[w(t) w(t+τ)] = δ(τ)
//
// n0 = 0.1 m⁻¹; G0 = Gq(n0) of the road class: A 16e-6 m³, ×4 per class up to H; v speed, f0 the
// lower cut-off, s an intensity scale. In a time simulation with step dt the noise is held over
// each step with variance 1/dt.
//
// f0 = 0 is the road of the inerter literature (Smith & Wang 2004): the road VELOCITY is white,
// q̇ = 2π n0 √(s·G0·v) w, with κ = s·G0·n0² in m³/cycle, so that RMS = 2π √(v κ) ‖G‖₂ for G the
// transfer function from q̇ to an output. q itself is then a random walk (no stationary law).
#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace isd::sim {

/// Gq(n0) in m³ for a road class 'A'…'H' (case-insensitive). Throws std::invalid_argument otherwise.
double road_class_g0(char road_class);

struct RoadSpec {
  char road_class = 'C';
  double speed_m_per_s = 20.0;
  std::optional<double> g0_m3;  ///< overrides the class's G0 when set
  double f0_hz = 0.01;
  double n0_per_m = 0.1;
  double intensity_scale = 1.0;

  double g0() const;                                    ///< the G0 in force
  double pole() const;                                  ///< a = 2π f0, 1/s (0: white road velocity)
  double gain() const;                                  ///< g = 2π n0 √(s G0 v)
  double stationary_variance() const;                   ///< var q = g² / (2a), m² (+∞ when f0 = 0)
  bool white_velocity() const { return f0_hz == 0.0; }  ///< f0 = 0: q̇ white, q a random walk
  double kappa() const;                                 ///< κ = s·G0·n0², m³/cycle (the H2 literature's)
  /// One-sided PSD of q in m²/Hz at temporal frequency f: G(f) = 2 g² / (a² + (2πf)²).
  /// (Two-sided S(ω) = g²/(2π(a² + ω²)) per rad/s; G(f) = 4π S(2πf).)
  double displacement_psd_one_sided(double f_hz) const;
  /// Throws std::invalid_argument naming the bad field (speed ≤ 0, f0 < 0, …). f0 = 0 is valid.
  void validate() const;
};

/// Standard normal variates from std::mt19937_64 by the Marsaglia polar method: the same sequence
/// on every platform and standard library (std::normal_distribution is not).
class NormalSource {
 public:
  explicit NormalSource(std::uint64_t seed);
  double operator()();
  /// out[i] = scale · (next variate), i = 0…n−1: the same sequence as n calls of operator().
  void fill(double* out, std::size_t n, double scale = 1.0);

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

/// n held-noise samples w_k ~ N(0, 1/dt), k = 0…n−1, from `seed`.
std::vector<double> white_noise(std::size_t n, double dt, std::uint64_t seed);

/// A road profile q_k = q(k·dt), k = 0…n−1, integrated with the same held noise and RK4 scheme as
/// the simulator, starting from a stationary draw of q(0).
std::vector<double> road_profile(const RoadSpec& road, std::size_t n, double dt, std::uint64_t seed);

}  // namespace isd::sim
