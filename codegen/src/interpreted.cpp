// The interpreted model table of isd/codegen/interpreted.h.
#include "isd/codegen/interpreted.h"

#include "isd/synth/tape.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace isd::codegen {
namespace {

using GiNaC::ex;

struct Impl {
  isd_model table{};
  int slot = -1;
  int n = 0, nu = 0, ny = 0, np = 0, nc = 0;
  bool nonlinear = false;
  size_t block = 0;                      // n·n + n·nu + ny·n + ny·nu: A, B, C, D row-major, one after the other
  size_t header = 0;                     // cache[0] = slot, cache[1 … 1+np) = p, then the block
  synth::Tape lin;                       // over p: the conditions, then the block's entries
  synth::Tape f, h;                      // over (p, x, u): the right-hand sides and the outputs
  synth::Tape delays;                    // over (p, speed)
  synth::Tape forces;                    // over p
  std::vector<int> wrt_p, wrt_x, wrt_u;  // variable indices of f's and h's tapes
  std::vector<int> used_params;          // the parameters f or h uses

  // Storage behind the table's pointers.
  std::string name, hash;
  std::vector<std::string> state_names, param_names, output_names, reasons, road_nodes, track_names, force_names,
      force_nodes;
  std::vector<const char*> state_ptrs, param_ptrs, output_ptrs, reason_ptrs, road_node_ptrs, track_ptrs, force_ptrs,
      force_node_ptrs;
  std::vector<double> defaults, lo, hi;
  std::vector<int> output_input_order, road_track;

  ~Impl();
};

std::array<std::atomic<const Impl*>, kInterpretedSlots> slots{};
std::mutex slot_mutex;

Impl::~Impl() {
  if (slot >= 0) slots[static_cast<size_t>(slot)].store(nullptr, std::memory_order_release);
}

const Impl& from_cache(const double* cache) {
  return *slots[static_cast<size_t>(cache[0])].load(std::memory_order_acquire);
}

// A scratch buffer per thread and purpose, grown once: the table's functions do not allocate after
// their first calls.
double* scratch(std::vector<double>& buffer, size_t size) {
  if (buffer.size() < size) buffer.resize(size);
  return buffer.data();
}
thread_local std::vector<double> tl_work, tl_out, tl_vars, tl_member;

int do_prepare(const Impl* m, int slot, const double* p, double* cache) {
  if (m == nullptr) return 1;  // a destroyed model: no admissible parameters
  const size_t nout = m->lin.n_outputs();
  double* out = scratch(tl_out, nout);
  m->lin.eval(p, out, scratch(tl_work, m->lin.work_size()));
  for (int k = 0; k < m->nc; ++k)
    if (!std::isfinite(out[k]) || out[k] == 0.0) return k + 1;
  for (size_t e = static_cast<size_t>(m->nc); e < nout; ++e)
    if (!std::isfinite(out[e])) return m->nc + 1;
  // What the compiled prepare() checks beyond A … D: its coefficients of f and h, which are not
  // finite exactly when a parameter they use is not (the cubic term ε·k3 with ε = NaN, say).
  for (const int k : m->used_params)
    if (!std::isfinite(p[k])) return m->nc + 1;
  cache[0] = slot;
  std::copy(p, p + m->np, cache + 1);
  std::copy(out + m->nc, out + nout, cache + m->header);
  return 0;
}

void do_delays(const Impl* m, const double* p, double speed, double* tau) {
  if (m == nullptr) return;
  double* v = scratch(tl_vars, static_cast<size_t>(m->np) + 1);
  std::copy(p, p + m->np, v);
  v[m->np] = speed;
  m->delays.eval(v, tau, scratch(tl_work, m->delays.work_size()));
}

void do_forces(const Impl* m, const double* p, double* intensity) {
  if (m == nullptr) return;
  m->forces.eval(p, intensity, scratch(tl_work, m->forces.work_size()));
}

template <size_t S>
int prepare_slot(const double* p, double* cache) {
  return do_prepare(slots[S].load(std::memory_order_acquire), static_cast<int>(S), p, cache);
}
template <size_t S>
void delays_slot(const double* p, double speed, double* tau) {
  do_delays(slots[S].load(std::memory_order_acquire), p, speed, tau);
}
template <size_t S>
void forces_slot(const double* p, double* intensity) {
  do_forces(slots[S].load(std::memory_order_acquire), p, intensity);
}

using PrepareFn = int (*)(const double*, double*);
using DelaysFn = void (*)(const double*, double, double*);
using ForcesFn = void (*)(const double*, double*);
template <size_t... I>
constexpr std::array<PrepareFn, sizeof...(I)> prepare_table(std::index_sequence<I...>) {
  return {&prepare_slot<I>...};
}
template <size_t... I>
constexpr std::array<DelaysFn, sizeof...(I)> delays_table(std::index_sequence<I...>) {
  return {&delays_slot<I>...};
}
template <size_t... I>
constexpr std::array<ForcesFn, sizeof...(I)> forces_table(std::index_sequence<I...>) {
  return {&forces_slot<I>...};
}
constexpr auto kPrepare = prepare_table(std::make_index_sequence<kInterpretedSlots>{});
constexpr auto kDelays = delays_table(std::make_index_sequence<kInterpretedSlots>{});
constexpr auto kForces = forces_table(std::make_index_sequence<kInterpretedSlots>{});

struct View {
  const double *A, *B, *C, *D;
};
View view(const Impl& m, const double* cache) {
  View v;
  v.A = cache + m.header;
  v.B = v.A + m.n * m.n;
  v.C = v.B + m.n * m.nu;
  v.D = v.C + m.ny * m.n;
  return v;
}

void mat_vec(const double* M, int rows, int cols, const double* x, double* y, bool add) {
  for (int i = 0; i < rows; ++i) {
    double s = add ? y[i] : 0.0;
    for (int j = 0; j < cols; ++j) s += M[i * cols + j] * x[j];
    y[i] = s;
  }
}

// The variables of f's and h's tapes: p, then x, then u.
double* tape_vars(const Impl& m, const double* cache, const double* x, const double* u) {
  double* v = scratch(tl_vars, static_cast<size_t>(m.np + m.n + m.nu));
  std::copy(cache + 1, cache + 1 + m.np, v);
  std::copy(x, x + m.n, v + m.np);
  std::copy(u, u + m.nu, v + m.np + m.n);
  return v;
}

void rhs(const double* cache, const double* x, const double* u, double* dxdt) {
  const Impl& m = from_cache(cache);
  if (!m.nonlinear) {
    double* y = scratch(tl_out, static_cast<size_t>(m.n));  // dxdt may alias x or u
    const View v = view(m, cache);
    mat_vec(v.A, m.n, m.n, x, y, false);
    mat_vec(v.B, m.n, m.nu, u, y, true);
    std::copy(y, y + m.n, dxdt);
    return;
  }
  const double* vars = tape_vars(m, cache, x, u);
  m.f.eval(vars, dxdt, scratch(tl_work, m.f.work_size()));
}

void outputs(const double* cache, const double* x, const double* u, double* y) {
  const Impl& m = from_cache(cache);
  if (!m.nonlinear) {
    double* t = scratch(tl_out, static_cast<size_t>(m.ny));
    const View v = view(m, cache);
    mat_vec(v.C, m.ny, m.n, x, t, false);
    mat_vec(v.D, m.ny, m.nu, u, t, true);
    std::copy(t, t + m.ny, y);
    return;
  }
  const double* vars = tape_vars(m, cache, x, u);
  m.h.eval(vars, y, scratch(tl_work, m.h.work_size()));
}

// J = ∂(tape)/∂(the variables wrt), row-major: rows the tape's outputs, columns wrt.
void tape_jacobian(const Impl& m, const synth::Tape& t, const std::vector<int>& wrt, const double* cache,
                   const double* x, const double* u, double* J) {
  const double* vars = tape_vars(m, cache, x, u);
  double* out = scratch(tl_out, t.n_outputs());
  t.eval_derivatives(vars, wrt.data(), wrt.size(), out, J, scratch(tl_work, t.work_size() * (1 + wrt.size())));
}

void jac_x(const double*, const double* cache, const double* x, const double* u, double* J) {
  const Impl& m = from_cache(cache);
  if (!m.nonlinear)
    std::memcpy(J, view(m, cache).A, sizeof(double) * static_cast<size_t>(m.n * m.n));
  else
    tape_jacobian(m, m.f, m.wrt_x, cache, x, u, J);
}
void jac_u(const double*, const double* cache, const double* x, const double* u, double* J) {
  const Impl& m = from_cache(cache);
  if (!m.nonlinear)
    std::memcpy(J, view(m, cache).B, sizeof(double) * static_cast<size_t>(m.n * m.nu));
  else
    tape_jacobian(m, m.f, m.wrt_u, cache, x, u, J);
}
void jac_p(const double*, const double* cache, const double* x, const double* u, double* J) {
  const Impl& m = from_cache(cache);
  tape_jacobian(m, m.f, m.wrt_p, cache, x, u, J);
}
void out_jac_x(const double*, const double* cache, const double* x, const double* u, double* J) {
  const Impl& m = from_cache(cache);
  if (!m.nonlinear)
    std::memcpy(J, view(m, cache).C, sizeof(double) * static_cast<size_t>(m.ny * m.n));
  else
    tape_jacobian(m, m.h, m.wrt_x, cache, x, u, J);
}
void out_jac_u(const double*, const double* cache, const double* x, const double* u, double* J) {
  const Impl& m = from_cache(cache);
  if (!m.nonlinear)
    std::memcpy(J, view(m, cache).D, sizeof(double) * static_cast<size_t>(m.ny * m.nu));
  else
    tape_jacobian(m, m.h, m.wrt_u, cache, x, u, J);
}

void linear(const double*, const double* cache, double* A, double* B, double* C, double* D) {
  const Impl& m = from_cache(cache);
  const View v = view(m, cache);
  std::memcpy(A, v.A, sizeof(double) * static_cast<size_t>(m.n * m.n));
  std::memcpy(B, v.B, sizeof(double) * static_cast<size_t>(m.n * m.nu));
  std::memcpy(C, v.C, sizeof(double) * static_cast<size_t>(m.ny * m.n));
  std::memcpy(D, v.D, sizeof(double) * static_cast<size_t>(m.ny * m.nu));
}

void linear_p(const double* p, const double* cache, double* dA, double* dB, double* dC, double* dD) {
  const Impl& m = from_cache(cache);
  const size_t np = static_cast<size_t>(m.np), nout = m.lin.n_outputs();
  double* out = scratch(tl_out, nout);
  double* d = scratch(tl_member, nout * np);  // d[e·np + k] = ∂out_e/∂p_k
  m.lin.eval_derivatives(p, m.wrt_p.data(), np, out, d, scratch(tl_work, m.lin.work_size() * (1 + np)));
  const size_t nA = static_cast<size_t>(m.n * m.n), nB = static_cast<size_t>(m.n * m.nu),
               nC = static_cast<size_t>(m.ny * m.n), nD = static_cast<size_t>(m.ny * m.nu);
  const double* base = d + static_cast<size_t>(m.nc) * np;
  for (size_t k = 0; k < np; ++k) {
    for (size_t e = 0; e < nA; ++e) dA[k * nA + e] = base[e * np + k];
    for (size_t e = 0; e < nB; ++e) dB[k * nB + e] = base[(nA + e) * np + k];
    for (size_t e = 0; e < nC; ++e) dC[k * nC + e] = base[(nA + nB + e) * np + k];
    for (size_t e = 0; e < nD; ++e) dD[k * nD + e] = base[(nA + nB + nC + e) * np + k];
  }
}

// Batched forms, structure of arrays: each member's cache, state and input gathered, then the
// scalar function (every member of one call is of one model, whose slot is cache[0·count + i]).
template <bool Rhs>
void batch(size_t count, const double* cache, const double* x, const double* u, double* out) {
  if (count == 0) return;
  const Impl& m = *slots[static_cast<size_t>(cache[0])].load(std::memory_order_acquire);
  const size_t nc = m.header + m.block, n = static_cast<size_t>(m.n), nu = static_cast<size_t>(m.nu);
  const size_t no = Rhs ? n : static_cast<size_t>(m.ny);
  std::vector<double>& buffer = tl_member;
  double* c = scratch(buffer, nc + n + nu + no);
  double *xi = c + nc, *ui = xi + n, *oi = ui + nu;
  for (size_t i = 0; i < count; ++i) {
    for (size_t k = 0; k < nc; ++k) c[k] = cache[k * count + i];
    for (size_t j = 0; j < n; ++j) xi[j] = x[j * count + i];
    for (size_t j = 0; j < nu; ++j) ui[j] = u[j * count + i];
    if (Rhs)
      rhs(c, xi, ui, oi);
    else
      outputs(c, xi, ui, oi);
    for (size_t j = 0; j < no; ++j) out[j * count + i] = oi[j];
  }
}
void rhs_batch(size_t count, const double* cache, const double* x, const double* u, double* dxdt) {
  batch<true>(count, cache, x, u, dxdt);
}
void outputs_batch(size_t count, const double* cache, const double* x, const double* u, double* y) {
  batch<false>(count, cache, x, u, y);
}

std::vector<const char*> pointers(const std::vector<std::string>& v) {
  std::vector<const char*> out;
  for (const auto& s : v) out.push_back(s.c_str());
  return out;
}

}  // namespace

isd::Model interpreted_model(const isd::synth::DerivedModel& d) {
  auto m = std::make_shared<Impl>();
  m->n = static_cast<int>(d.states.size());
  m->nu = static_cast<int>(d.inputs.size());
  m->ny = static_cast<int>(d.outputs.size());
  m->np = static_cast<int>(d.params.size());
  m->nc = static_cast<int>(d.conditions.size());
  m->nonlinear = d.nonlinear;
  m->block = static_cast<size_t>(m->n * m->n + m->n * m->nu + m->ny * m->n + m->ny * m->nu);
  m->header = 1 + static_cast<size_t>(m->np);

  // The linearisation as the emitter makes it (emit.cpp): ∂f/∂x, ∂f/∂u, ∂h/∂x, ∂h/∂u of the raw
  // equations at x = 0, u = 0.
  GiNaC::exmap zero;
  for (const auto& s : d.states) zero[s] = 0;
  for (const auto& s : d.inputs) zero[s] = 0;
  std::vector<ex> lin;
  for (const auto& c : d.conditions) lin.push_back(c.expr);
  auto jacobian = [&](const std::vector<ex>& exprs, const std::vector<GiNaC::symbol>& by) {
    for (const ex& e : exprs)
      for (const auto& s : by) lin.push_back(e.diff(s).subs(zero));
  };
  jacobian(d.rhs, d.states);
  jacobian(d.rhs, d.inputs);
  jacobian(d.outputs, d.states);
  jacobian(d.outputs, d.inputs);
  m->lin = synth::Tape(lin, d.params);

  std::vector<GiNaC::symbol> pxu(d.params.begin(), d.params.end());
  pxu.insert(pxu.end(), d.states.begin(), d.states.end());
  pxu.insert(pxu.end(), d.inputs.begin(), d.inputs.end());
  m->f = synth::Tape(d.rhs, pxu);
  m->h = synth::Tape(d.outputs, pxu);
  for (int k = 0; k < m->np; ++k) {
    m->wrt_p.push_back(k);
    auto uses = [&](const std::vector<ex>& v) {
      return std::any_of(v.begin(), v.end(), [&](const ex& e) { return e.has(d.params[static_cast<size_t>(k)]); });
    };
    if (uses(d.rhs) || uses(d.outputs)) m->used_params.push_back(k);
  }
  for (int k = 0; k < m->n; ++k) m->wrt_x.push_back(m->np + k);
  for (int k = 0; k < m->nu; ++k) m->wrt_u.push_back(m->np + m->n + k);
  if (d.several_inputs) {
    std::vector<GiNaC::symbol> ps(d.params.begin(), d.params.end());
    ps.push_back(d.speed);
    m->delays = synth::Tape(d.road_delay, ps);
    m->forces = synth::Tape(d.force_intensity, d.params);
  }

  m->name = d.name;
  char digest[64];
  std::snprintf(digest, sizeof digest, "interpreted-%016llx%016llx", static_cast<unsigned long long>(m->lin.digest()),
                static_cast<unsigned long long>(m->f.digest() ^ (m->h.digest() * 3)));
  m->hash = digest;
  m->state_names = d.state_names;
  m->param_names = d.param_names;
  m->output_names = d.output_names;
  for (const auto& c : d.conditions) m->reasons.push_back(c.reason);
  m->reasons.push_back("a parameter-derived coefficient is not finite (a parameter is NaN, infinite or out of range)");
  m->defaults = d.param_default;
  for (size_t i = 0; i < d.params.size(); ++i) {
    m->lo.push_back(i < d.param_lo.size() ? d.param_lo[i] : NAN);
    m->hi.push_back(i < d.param_hi.size() ? d.param_hi[i] : NAN);
  }
  m->output_input_order = d.output_input_order;
  m->road_nodes = d.road_nodes;
  m->road_track = d.road_track;
  m->track_names = d.track_names;
  m->force_names = d.force_names;
  m->force_nodes = d.force_nodes;
  m->state_ptrs = pointers(m->state_names);
  m->param_ptrs = pointers(m->param_names);
  m->output_ptrs = pointers(m->output_names);
  m->reason_ptrs = pointers(m->reasons);
  m->road_node_ptrs = pointers(m->road_nodes);
  m->track_ptrs = pointers(m->track_names);
  m->force_ptrs = pointers(m->force_names);
  m->force_node_ptrs = pointers(m->force_nodes);

  {
    std::lock_guard<std::mutex> lock(slot_mutex);
    for (int s = 0; s < kInterpretedSlots && m->slot < 0; ++s)
      if (slots[static_cast<size_t>(s)].load(std::memory_order_acquire) == nullptr) {
        m->slot = s;
        slots[static_cast<size_t>(s)].store(m.get(), std::memory_order_release);
      }
  }
  if (m->slot < 0)
    throw std::invalid_argument("all " + std::to_string(kInterpretedSlots) + " interpreted-model slots are in use");

  auto ptr = [](const auto& v) { return v.empty() ? nullptr : v.data(); };
  isd_model& t = m->table;
  t.abi_version = ISD_MODEL_ABI_VERSION;
  t.name = m->name.c_str();
  t.source_hash = m->hash.c_str();
  t.n_states = m->n;
  t.n_params = m->np;
  t.n_outputs = m->ny;
  t.n_cache = static_cast<int>(m->header + m->block);
  t.state_names = ptr(m->state_ptrs);
  t.param_names = ptr(m->param_ptrs);
  t.output_names = ptr(m->output_ptrs);
  t.param_default = ptr(m->defaults);
  t.param_lo = ptr(m->lo);
  t.param_hi = ptr(m->hi);
  t.input_order = d.input_order;
  t.output_input_order = ptr(m->output_input_order);
  t.is_nonlinear = d.nonlinear ? (d.nonsmooth ? 2 : 1) : 0;
  t.prepare = kPrepare[static_cast<size_t>(m->slot)];
  t.n_reasons = static_cast<int>(m->reasons.size());
  t.reasons = m->reason_ptrs.data();
  t.rhs = rhs;
  t.outputs = outputs;
  t.jac_x = jac_x;
  t.jac_u = jac_u;
  t.jac_p = jac_p;
  t.out_jac_x = out_jac_x;
  t.out_jac_u = out_jac_u;
  t.linear = linear;
  t.rhs_batch = rhs_batch;
  t.outputs_batch = outputs_batch;
  t.simulate_road = nullptr;
  t.simulate_road_batch = nullptr;
  t.linear_p = linear_p;
  if (d.several_inputs) {
    t.n_roads = static_cast<int>(m->road_nodes.size());
    t.road_nodes = ptr(m->road_node_ptrs);
    t.road_track = ptr(m->road_track);
    t.n_tracks = static_cast<int>(m->track_names.size());
    t.track_names = ptr(m->track_ptrs);
    t.n_forces = static_cast<int>(m->force_names.size());
    t.force_names = ptr(m->force_ptrs);
    t.force_nodes = ptr(m->force_node_ptrs);
    t.road_delays = kDelays[static_cast<size_t>(m->slot)];
    t.force_intensities = kForces[static_cast<size_t>(m->slot)];
  }
  t.target = "";
  t.batch_lanes = 0;
  const isd_model* table = &m->table;
  return isd::Model(table, std::shared_ptr<void>(m));
}

}  // namespace isd::codegen
