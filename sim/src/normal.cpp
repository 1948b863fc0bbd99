// NormalSource (road.h): standard normal variates that are the same for a seed on every build.
//
// Eight xoshiro256++ streams (Blackman & Vigna 2021), one per lane, each seeded with four words of
// splitmix64(seed). A lane turns one 64-bit word w into a normal by the 256-layer ziggurat of
// Marsaglia & Tsang (2000) (tables: ziggurat_tables.hpp): bits 0–7 pick the layer i, bit 8 the
// sign, bits 12–63 the uniform u = m / 2^52; if m < K[i] the variate is ±u·X[i] (one multiply), else
// the lane's own stream continues through the tail or wedge test in scalar code (≈1.2 % of words).
// Variate 8r + j is lane j's r-th, so the interleave is fixed by the lane count, not by the vector
// width, and each lane's stream is consumed in the same order whichever path ran.
//
// Same bits everywhere: the random bits are integer arithmetic; the fast path is one rounding
// (u·X[i], exact u) and the sign an exact bit flip; this file is compiled with -ffp-contract=off
// (sim/CMakeLists.txt) so that no build fuses the slow paths' multiply-adds; and libm's exp/log
// appear only on the slow paths. The vector kernels below are the same source compiled for three
// instruction sets and chosen at run time: they differ in speed only.
#include "isd/sim/road.h"

#include "ziggurat_tables.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace isd::sim {
namespace {

using namespace detail::ziggurat;
constexpr std::size_t L = NormalSource::kLanes;
using State = std::uint64_t[4][L];

constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

std::uint64_t splitmix64(std::uint64_t& z) {
  std::uint64_t r = (z += 0x9E3779B97F4A7C15u);
  r = (r ^ (r >> 30)) * 0xBF58476D1CE4E5B9u;
  r = (r ^ (r >> 27)) * 0x94D049BB133111EBu;
  return r ^ (r >> 31);
}

/// One xoshiro256++ step of lane j (the vector kernels do the same for all lanes at once).
inline std::uint64_t next(State& s, std::size_t j) {
  const std::uint64_t w = rotl(s[0][j] + s[3][j], 23) + s[0][j], t = s[1][j] << 17;
  s[2][j] ^= s[0][j];
  s[3][j] ^= s[1][j];
  s[1][j] ^= s[2][j];
  s[0][j] ^= s[3][j];
  s[2][j] ^= t;
  s[3][j] = rotl(s[3][j], 45);
  return w;
}

double bits_to_double(std::uint64_t b) {
  double d;
  std::memcpy(&d, &b, sizeof d);
  return d;
}
std::uint64_t double_to_bits(double d) {
  std::uint64_t b;
  std::memcpy(&b, &d, sizeof b);
  return b;
}

/// u = m / 2^52 ∈ [0, 1) for m = w >> 12, exactly: 1.m − 1 (Sterbenz: the subtraction is exact).
double unit(std::uint64_t w) { return bits_to_double(0x3FF0000000000000u | (w >> 12)) - 1.0; }
/// (m + ½) / 2^52 ∈ (0, 1): a uniform that is never 0, for the tail's logarithms.
double open_unit(std::uint64_t w) { return (static_cast<double>(w >> 12) + 0.5) * 0x1p-52; }
double with_sign(double x, std::uint64_t w) { return bits_to_double(double_to_bits(x) ^ ((w & 0x100u) << 55)); }

/// The rest of lane j's variate after its word w missed the fast path: the tail beyond r for the
/// base layer (Marsaglia 1964), the wedge test otherwise, and on rejection a fresh word — the same
/// loop as the fast path, in scalar code. Kept out of line so that it is compiled once, for the
/// baseline instruction set, whichever vector kernel calls it.
[[gnu::noinline]] double slow(State& s, std::size_t j, std::uint64_t w) {
  for (;;) {
    const std::uint64_t i = w & 0xFF, m = w >> 12;
    if (m < kK[i]) return with_sign(unit(w) * kX[i], w);
    if (i == 0) {
      double x, y;
      do {
        x = -std::log(open_unit(next(s, j))) / kR;
        y = -std::log(open_unit(next(s, j)));
      } while (y + y < x * x);
      return with_sign(kR + x, w);
    }
    const double x = unit(w) * kX[i];
    if (kF[i] + unit(next(s, j)) * (kF[i + 1] - kF[i]) < std::exp(-0.5 * x * x)) return with_sign(x, w);
    w = next(s, j);
  }
}

/// `rounds` rounds of L variates into out (scaled): all lanes step together, the rare lanes that
/// miss the fast path are finished by slow() before the next round uses their stream.
[[gnu::always_inline]] inline void rounds_body(State& s, double* __restrict out, std::size_t rounds, double scale) {
  for (std::size_t r = 0; r < rounds; ++r, out += L) {
    std::uint64_t w[L], miss[L], any = 0;
    for (std::size_t j = 0; j < L; ++j) w[j] = next(s, j);  // inlined: the lanes vectorise
    for (std::size_t j = 0; j < L; ++j) {
      const std::uint64_t i = w[j] & 0xFF;
      out[j] = scale * with_sign(unit(w[j]) * kX[i], w[j]);
      miss[j] = (w[j] >> 12) >= kK[i];
      any |= miss[j];
    }
    if (any != 0)
      for (std::size_t j = 0; j < L; ++j)
        if (miss[j] != 0) out[j] = scale * slow(s, j, w[j]);
  }
}

using Kernel = void (*)(State&, double*, std::size_t, double);

void rounds_baseline(State& s, double* out, std::size_t rounds, double scale) { rounds_body(s, out, rounds, scale); }

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
// sim/ is not built with -march=native (Eigen's ABI, see sim/CMakeLists.txt); these two kernels are
// the only code here that uses wider vectors, and no Eigen type crosses them.
[[gnu::target("avx2")]] void rounds_avx2(State& s, double* out, std::size_t rounds, double scale) {
  rounds_body(s, out, rounds, scale);
}
// The AVX-512 kernel spells out what the compiler would not (two table gathers, a mask compare):
// the same integer steps and the same single multiply as rounds_body, so the same bits.
[[gnu::target("avx512f")]] void rounds_avx512(State& s, double* out, std::size_t rounds, double scale) {
  static_assert(L == 8, "one 512-bit register of lanes");
  __m512i s0 = _mm512_loadu_si512(s[0]), s1 = _mm512_loadu_si512(s[1]), s2 = _mm512_loadu_si512(s[2]),
          s3 = _mm512_loadu_si512(s[3]);
  const __m512i low8 = _mm512_set1_epi64(0xFF), sign = _mm512_set1_epi64(0x100),
                one = _mm512_set1_epi64(0x3FF0000000000000);
  const __m512d vscale = _mm512_set1_pd(scale), vone = _mm512_set1_pd(1.0);
  for (std::size_t r = 0; r < rounds; ++r, out += L) {
    const __m512i w = _mm512_add_epi64(_mm512_rol_epi64(_mm512_add_epi64(s0, s3), 23), s0);
    const __m512i t = _mm512_slli_epi64(s1, 17);
    s2 = _mm512_xor_si512(s2, s0);
    s3 = _mm512_xor_si512(s3, s1);
    s1 = _mm512_xor_si512(s1, s2);
    s0 = _mm512_xor_si512(s0, s3);
    s2 = _mm512_xor_si512(s2, t);
    s3 = _mm512_rol_epi64(s3, 45);
    const __m512i i = _mm512_and_si512(w, low8), m = _mm512_srli_epi64(w, 12);
    const __m512d u = _mm512_sub_pd(_mm512_castsi512_pd(_mm512_or_si512(m, one)), vone);
    const __m512d x = _mm512_mul_pd(u, _mm512_i64gather_pd(i, kX, 8));
    const __m512i sx = _mm512_xor_si512(_mm512_castpd_si512(x), _mm512_slli_epi64(_mm512_and_si512(w, sign), 55));
    _mm512_storeu_pd(out, _mm512_mul_pd(vscale, _mm512_castsi512_pd(sx)));
    const __mmask8 miss = _mm512_cmpge_epu64_mask(m, _mm512_i64gather_epi64(i, kK, 8));
    if (miss != 0) {
      std::uint64_t wl[L];
      _mm512_storeu_si512(wl, w);
      _mm512_storeu_si512(s[0], s0);
      _mm512_storeu_si512(s[1], s1);
      _mm512_storeu_si512(s[2], s2);
      _mm512_storeu_si512(s[3], s3);
      for (std::size_t j = 0; j < L; ++j)
        if ((miss >> j) & 1u) out[j] = scale * slow(s, j, wl[j]);
      s0 = _mm512_loadu_si512(s[0]);
      s1 = _mm512_loadu_si512(s[1]);
      s2 = _mm512_loadu_si512(s[2]);
      s3 = _mm512_loadu_si512(s[3]);
    }
  }
  _mm512_storeu_si512(s[0], s0);
  _mm512_storeu_si512(s[1], s1);
  _mm512_storeu_si512(s[2], s2);
  _mm512_storeu_si512(s[3], s3);
}
Kernel pick_kernel() {
  __builtin_cpu_init();
  const bool avx512 = __builtin_cpu_supports("avx512f"), avx2 = __builtin_cpu_supports("avx2");
  // ISD_NORMAL_KERNEL=baseline|avx2 runs a narrower kernel, so that the tests can check on one
  // machine that every kernel gives the same bits (tests/sim/CMakeLists.txt).
  if (const char* e = std::getenv("ISD_NORMAL_KERNEL")) {
    if (std::strcmp(e, "baseline") == 0) return rounds_baseline;
    if (std::strcmp(e, "avx2") == 0 && avx2) return rounds_avx2;
  }
  if (avx512) return rounds_avx512;
  if (avx2) return rounds_avx2;
  return rounds_baseline;
}
#else
Kernel pick_kernel() { return rounds_baseline; }
#endif

Kernel kernel() {
  static const Kernel chosen = pick_kernel();  // a function-local static: safe in static initialisers
  return chosen;
}

}  // namespace

NormalSource::NormalSource(std::uint64_t seed) {
  // splitmix64 advances its counter by 0x9E3779B97F4A7C15, the very offset the simulator adds for
  // its second stream (kInitialStateStream): started at seed itself, NormalSource(seed + that) would
  // hold this source's words shifted by one. An odd multiplier first makes that a shift by ~1.5·10^19 words.
  std::uint64_t z = seed * 0xD1342543DE82EF95u;
  for (std::size_t j = 0; j < L; ++j)
    for (std::size_t k = 0; k < 4; ++k) state_[k][j] = splitmix64(z);  // never all zero (splitmix is a bijection)
}

void NormalSource::refill() {
  kernel()(state_, buffer_, kBuffer / L, 1.0);
  pos_ = 0;
}

void NormalSource::fill(double* out, std::size_t n, double scale) {
  // What the buffer still holds comes first; whole rounds go straight into out; the rest through the
  // buffer again. scale·x is the same product on either path, so the sequence is operator()'s.
  std::size_t i = 0;
  for (; i < n && pos_ < kBuffer; ++i) out[i] = scale * buffer_[pos_++];
  const std::size_t rounds = (n - i) / L;
  kernel()(state_, out + i, rounds, scale);
  i += rounds * L;
  if (i < n) {
    refill();
    for (; i < n; ++i) out[i] = scale * buffer_[pos_++];
  }
}

}  // namespace isd::sim
