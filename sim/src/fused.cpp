// The driver of the models' fused road kernels (isd_model::simulate_road / simulate_road_batch):
// the same runs as simulation.cpp's generic loops, with the RK4 loop inside the model.
#include "isd/sim/analysis.h"

#include "simulation_internal.hpp"

#include "isd/support/interrupt.h"
#include "isd/support/progress.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace isd::sim::detail {
namespace {

// ------------------------------------------------------------------------------------------------
// Fused kernels (isd_model::simulate_road / simulate_road_batch, when the model provides them).
// The noise is drawn in blocks with NormalSource::fill (the same sequence as one src() a step), and
// each block is cut at the end of the transient and at the batch boundaries, so that one kernel
// call accumulates into exactly one batch. The kernel adds y² in step order from 0 for each batch,
// as the generic loops do, so the batch sums see the same additions.
// ------------------------------------------------------------------------------------------------
constexpr std::size_t kFusedBlock = 1024;

/// Cuts the steps [i, i + len) of a noise block into segments that lie in one phase (transient, or
/// one batch of the recorded part). `fn(seg_begin, seg_len, batch_or_-1)`; fn returns false to stop.
/// Calls `flush(batch)` after the last step of each batch.
template <class Fn, class Flush>
bool for_segments(const SimPlan& P, std::uint64_t i, std::uint64_t len, std::uint64_t& batch, Fn&& fn, Flush&& flush) {
  const std::uint64_t B = static_cast<std::uint64_t>(P.batches);
  std::uint64_t off = 0;
  while (off < len) {
    const std::uint64_t at = i + off;
    std::uint64_t seg = len - off;
    long rec_batch = -1;
    std::uint64_t end_of_batch = 0;
    if (at < P.transient) {
      seg = std::min(seg, P.transient - at);
    } else {
      end_of_batch = P.samples * (batch + 1) / B;  // batch b holds samples [N·b/B, N·(b+1)/B)
      seg = std::min(seg, end_of_batch - (at - P.transient));
      rec_batch = static_cast<long>(batch);
    }
    if (!fn(off, seg, rec_batch)) return false;
    off += seg;
    if (rec_batch >= 0 && at + seg - P.transient == end_of_batch) {
      flush(batch);
      ++batch;
    }
  }
  return true;
}

}  // namespace

RmsResult run_scalar_fused(const Model& model, const double* cache, const SimPlan& P, const SimOptions& o) {
  const int n = model.n_states(), ny = model.n_outputs();
  const auto kernel = model->simulate_road;
  std::vector<double> z(static_cast<size_t>(n) + 1, 0.0), noise(kFusedBlock);
  z[static_cast<size_t>(n)] = P.q0;
  std::vector<double> sy(static_cast<size_t>(ny), 0.0), sy2(static_cast<size_t>(ny), 0.0);
  std::vector<double> bsum(static_cast<size_t>(ny) * static_cast<size_t>(P.batches), 0.0);
  NormalSource src(o.seed);
  const std::uint64_t total = P.transient + P.samples;
  std::uint64_t batch = 0;
  std::string msg;
  for (std::uint64_t i = 0; i < total; i += kFusedBlock) {
    support::throw_if_abandoned();  // Ctrl-C in Python (interrupt.h)
    support::report_progress(i, total);
    const std::uint64_t len = std::min<std::uint64_t>(kFusedBlock, total - i);
    src.fill(noise.data(), static_cast<size_t>(len), P.wscale);
    const bool ok = for_segments(
        P, i, len, batch,
        [&](std::uint64_t off, std::uint64_t seg, long rec) {
          const size_t done = kernel(cache, z.data(), noise.data() + off, static_cast<size_t>(seg), P.h, P.a, P.g,
                                     o.blowup, rec >= 0 ? sy.data() : nullptr, rec >= 0 ? sy2.data() : nullptr);
          if (done == seg) return true;
          int j = 0;
          while (j < n && std::fabs(z[static_cast<size_t>(j)]) <= o.blowup) ++j;
          msg = divergence_message(model, j, z[static_cast<size_t>(j)], static_cast<double>(i + off + done + 1) * P.h,
                                   static_cast<double>(P.transient) * P.h);
          return false;
        },
        [&](std::uint64_t b) {
          for (int oi = 0; oi < ny; ++oi) {
            bsum[static_cast<size_t>(oi) * static_cast<size_t>(P.batches) + b] += sy2[static_cast<size_t>(oi)];
            sy[static_cast<size_t>(oi)] = sy2[static_cast<size_t>(oi)] = 0.0;
          }
        });
    if (!ok) return failure(RmsMethod::Simulation, Status::Diverged, msg);
  }
  return finish_scalar(model, P, bsum);
}

void run_batch_fused(const Model& model, const double* cache, std::size_t cnt, const SimPlan& P, double blowup,
                     std::uint64_t seed, std::vector<double>& bsum, std::vector<std::string>& message,
                     std::vector<char>& alive_out) {
  const int n = model.n_states(), ny = model.n_outputs();
  const auto kernel = model->simulate_road_batch;
  const size_t nc = static_cast<size_t>(n) * cnt, yc = static_cast<size_t>(ny) * cnt;
  std::vector<double> x(nc, 0.0), sy(yc, 0.0), sy2(yc, 0.0), noise(kFusedBlock);
  std::vector<unsigned char> alive(cnt, 1), alive_before(cnt);
  std::vector<size_t> fail(cnt, 0);
  double q = P.q0;
  NormalSource src(seed);
  const std::uint64_t total = P.transient + P.samples;
  const size_t B = static_cast<size_t>(P.batches);
  std::uint64_t batch = 0;
  for (std::uint64_t i = 0; i < total; i += kFusedBlock) {
    support::throw_if_abandoned();  // Ctrl-C in Python (interrupt.h)
    const std::uint64_t len = std::min<std::uint64_t>(kFusedBlock, total - i);
    src.fill(noise.data(), static_cast<size_t>(len), P.wscale);
    const bool ok = for_segments(
        P, i, len, batch,
        [&](std::uint64_t off, std::uint64_t seg, long rec) {
          // The kernel sets members that leave the bounds aside itself (alive, fail_step).
          std::copy(alive.begin(), alive.end(), alive_before.begin());
          const std::uint64_t r =
              kernel(cnt, cache, x.data(), &q, noise.data() + off, static_cast<size_t>(seg), P.h, P.a, P.g, blowup,
                     alive.data(), fail.data(), rec >= 0 ? sy.data() : nullptr, rec >= 0 ? sy2.data() : nullptr);
          const double tr = static_cast<double>(P.transient) * P.h;
          for (size_t m = 0; m < cnt; ++m) {
            if (!alive_before[m] || alive[m]) continue;
            int j = 0;
            while (j < n && std::fabs(x[static_cast<size_t>(j) * cnt + m]) <= blowup) ++j;
            const double t = static_cast<double>(i + off + fail[m] + 1) * P.h;
            message[m] = divergence_message(model, j, x[static_cast<size_t>(std::min(j, n - 1)) * cnt + m], t, tr);
          }
          if (r == seg) return true;
          // The road itself left the bounds: cannot happen for a validated road; as in run_batch.
          const double t = static_cast<double>(i + off + r + 1) * P.h;
          for (size_t m = 0; m < cnt; ++m)
            if (alive[m]) {
              alive[m] = 0;
              message[m] = divergence_message(model, n, q, t, tr);
            }
          return false;
        },
        [&](std::uint64_t b) {
          for (size_t m = 0; m < cnt; ++m)
            for (int oi = 0; oi < ny; ++oi) {
              const size_t k = static_cast<size_t>(oi) * cnt + m;
              if (alive[m]) bsum[(m * static_cast<size_t>(ny) + static_cast<size_t>(oi)) * B + b] += sy2[k];
              sy[k] = sy2[k] = 0.0;
            }
        });
    if (!ok) break;
  }
  for (size_t m = 0; m < cnt; ++m) alive_out[m] = static_cast<char>(alive[m]);
}

}  // namespace isd::sim::detail
