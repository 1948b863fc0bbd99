// The implicit simulation driver (docs/analysis.md, "Integrators"): SUNDIALS CVODE, variable-order
// BDF with Newton iterations on the model's emitted Jacobian jac_x and a dense LU, for networks
// whose fastest mode makes RK4 at the requested dt unstable (a Maxwell top mount, a bushing).
//
// The road is the RK4 drivers' held-noise road, step for step: w_k is drawn from the same stream,
// q at the breakpoints t_k = k·dt is the same road_rk4 sequence (so road_profile(), RK4 and CVODE
// see one road), and outputs are recorded at the start of every step with u = (q_k, q̇_k, 0),
// q̇_k = −a q_k + g w_k, exactly as RK4 records them. Inside a step the right-hand side is smooth,
// and q is known in closed form (the filter is linear with a constant input):
//   q(t_k + s) = q_k + q̇_k (1 − e^{−a s})/a,   q̇(t_k + s) = q̇_k e^{−a s}   (a = 0: q_k + q̇_k s),
// whose value at s = dt differs from road_rk4's q_next by q̇_k·dt·(a dt)⁴/120 (1e-19 relative at
// f0 = 0.01 Hz, dt = 1 ms): below rounding. So CVODE integrates x alone, one step of dt at a time,
// and is re-initialised at every breakpoint: w jumps there, and a BDF history carried across the
// jump would difference through it.
#include "isd/sim/analysis.h"

#include "analysis_internal.hpp"
#include "road_step.hpp"
#include "simulation_internal.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "isd/support/interrupt.h"
#include "isd/support/progress.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

namespace isd::sim::detail {
namespace {

/// The smallest absolute tolerance scale of a state, SI units (m, m/s, N): the run starts from
/// rest, where every state's own size is still 0.
constexpr double kMinStateScale = 1e-6;

/// What the callbacks see of the current step.
struct Step {
  const isd_model* m = nullptr;
  const double* p = nullptr;
  const double* cache = nullptr;
  int n = 0;
  double a = 0, q0 = 0, qd0 = 0;
  std::vector<double> jac;  // n × n, row-major (jac_x's layout)
  bool finite = true;       // the last rhs was finite

  void road_at(double s, double* u) const {
    const double e = std::exp(-a * s);
    const double phi = a > 0 ? -std::expm1(-a * s) / a : s;
    u[0] = q0 + qd0 * phi;
    u[1] = qd0 * e;
    u[2] = 0.0;
  }
};

int cv_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
  auto* st = static_cast<Step*>(data);
  double u[ISD_N_INPUTS];
  st->road_at(t, u);
  double* f = N_VGetArrayPointer(ydot);
  st->m->rhs(st->cache, N_VGetArrayPointer(y), u, f);
  for (int j = 0; j < st->n; ++j)
    if (!std::isfinite(f[j])) return 1;  // recoverable: CVODE retries with a smaller step, then fails
  return 0;
}

int cv_jac(sunrealtype t, N_Vector y, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector, N_Vector) {
  auto* st = static_cast<Step*>(data);
  double u[ISD_N_INPUTS];
  st->road_at(t, u);
  st->m->jac_x(st->p, st->cache, N_VGetArrayPointer(y), u, st->jac.data());
  for (int j = 0; j < st->n; ++j) {
    double* col = SUNDenseMatrix_Column(J, j);  // column-major
    for (int i = 0; i < st->n; ++i) col[i] = st->jac[static_cast<size_t>(i * st->n + j)];
  }
  return 0;
}

void cv_error(int, const char*, const char* function, char* msg, void* data) {
  auto* out = static_cast<std::string*>(data);
  *out = std::string(function) + ": " + msg;
}

/// Owns the SUNDIALS objects of one run (freed in reverse order of creation).
struct Solver {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr, atol = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver ls = nullptr;
  void* mem = nullptr;
  Solver() = default;
  Solver(const Solver&) = delete;
  Solver& operator=(const Solver&) = delete;
  ~Solver() {
    if (mem != nullptr) CVodeFree(&mem);
    if (ls != nullptr) SUNLinSolFree(ls);
    if (A != nullptr) SUNMatDestroy(A);
    if (atol != nullptr) N_VDestroy(atol);
    if (y != nullptr) N_VDestroy(y);
    if (ctx != nullptr) SUNContext_Free(&ctx);
  }
};

RmsResult setup_failed(const Model& model, const char* what) {
  return failure(RmsMethod::Simulation, Status::Unsupported,
                 "CVODE could not be set up for '" + model.name() + "': " + what);
}

}  // namespace

RmsResult run_scalar_cvode(const Model& model, const double* p, const double* cache, const SimPlan& P,
                           const SimOptions& o, Recorder* rec) {
  const int n = model.n_states(), ny = model.n_outputs();
  Step st;
  st.m = &model.raw();
  st.p = p;
  st.cache = cache;
  st.n = n;
  st.a = P.a;
  st.jac.assign(static_cast<size_t>(n) * static_cast<size_t>(n), 0.0);
  std::string cv_message;
  Solver s;
  // SUNDIALS 6: the first argument is the MPI communicator, none here.
  if (SUNContext_Create(nullptr, &s.ctx) != 0) return setup_failed(model, "SUNContext_Create");
  s.y = N_VNew_Serial(n, s.ctx);
  s.atol = N_VNew_Serial(n, s.ctx);
  s.A = SUNDenseMatrix(n, n, s.ctx);
  if (s.y == nullptr || s.atol == nullptr || s.A == nullptr) return setup_failed(model, "out of memory");
  s.ls = SUNLinSol_Dense(s.y, s.A, s.ctx);
  s.mem = CVodeCreate(CV_BDF, s.ctx);
  if (s.ls == nullptr || s.mem == nullptr) return setup_failed(model, "out of memory");
  double* x = N_VGetArrayPointer(s.y);
  double* atol = N_VGetArrayPointer(s.atol);
  std::fill(x, x + n, 0.0);
  std::fill(atol, atol + n, o.rtol * kMinStateScale);
  if (CVodeSetErrHandlerFn(s.mem, cv_error, &cv_message) != CV_SUCCESS ||
      CVodeInit(s.mem, cv_rhs, 0.0, s.y) != CV_SUCCESS || CVodeSVtolerances(s.mem, o.rtol, s.atol) != CV_SUCCESS ||
      CVodeSetUserData(s.mem, &st) != CV_SUCCESS || CVodeSetLinearSolver(s.mem, s.ls, s.A) != CV_SUCCESS ||
      // Without an emitted Jacobian CVODE's difference quotients stand in.
      (st.m->jac_x != nullptr && CVodeSetJacFn(s.mem, cv_jac) != CV_SUCCESS) ||
      // One call covers one dt; a step that needs this many internal steps is a failure to report.
      CVodeSetMaxNumSteps(s.mem, 100000) != CV_SUCCESS)
    return setup_failed(model, cv_message.empty() ? "option refused" : cv_message.c_str());

  std::vector<double> scale(static_cast<size_t>(n), kMinStateScale), y(static_cast<size_t>(ny));
  std::vector<double> bsum(static_cast<size_t>(ny) * static_cast<size_t>(P.batches), 0.0);
  NormalSource src(o.seed);
  const double h = P.h;
  const std::uint64_t total = P.transient + P.samples;
  const std::uint64_t B = static_cast<std::uint64_t>(P.batches);
  std::uint64_t batch = 0, next_boundary = P.samples / B;
  double q = P.q0;
  RoadStages road;
  for (std::uint64_t i = 0; i < total; ++i) {
    if ((i & 0x3FFF) == 0) {
      support::throw_if_abandoned();  // Ctrl-C in Python (interrupt.h)
      support::report_progress(i, total);
    }
    road_rk4(P.a, P.g * (P.wscale * src()), h, q, road);
    if (i >= P.transient) {  // the recording of run_scalar (simulation.cpp), unchanged
      const std::uint64_t k = i - P.transient;
      if (k == next_boundary) {
        ++batch;
        next_boundary = P.samples * (batch + 1) / B;
      }
      const double u[ISD_N_INPUTS] = {road.q[0], road.qd[0], 0.0};
      model->outputs(cache, x, u, y.data());
      double* bs = bsum.data() + batch;
      for (int oi = 0; oi < ny; ++oi) bs[oi * P.batches] += y[static_cast<size_t>(oi)] * y[static_cast<size_t>(oi)];
      if (rec != nullptr && k % static_cast<std::uint64_t>(rec->decimate) == 0) {
        rec->th->t.push_back(static_cast<double>(k) * h);
        rec->th->q.push_back(road.q[0]);
        for (int oi = 0; oi < ny; ++oi) rec->th->y[static_cast<size_t>(oi)].push_back(y[static_cast<size_t>(oi)]);
      }
    }
    st.q0 = q;
    st.qd0 = road.qd[0];
    // Each state's error is measured against its own size so far (states are m, m/s and N, decades
    // apart): atol_j = rtol · max|x_j|.
    for (int j = 0; j < n; ++j) {
      scale[static_cast<size_t>(j)] = std::max(scale[static_cast<size_t>(j)], std::fabs(x[j]));
      atol[j] = o.rtol * scale[static_cast<size_t>(j)];
    }
    double t = 0;
    int flag = CVodeReInit(s.mem, 0.0, s.y);
    if (flag == CV_SUCCESS) flag = CVodeSVtolerances(s.mem, o.rtol, s.atol);
    if (flag == CV_SUCCESS) flag = CVodeSetStopTime(s.mem, h);
    if (flag == CV_SUCCESS) flag = CVode(s.mem, h, s.y, &t, CV_NORMAL);
    if (flag < 0) {
      char* name = CVodeGetReturnFlagName(flag);  // malloc'ed by SUNDIALS
      std::ostringstream os;
      os << "simulation of '" << model.name() << "' by CVODE failed in the step from t = " << static_cast<double>(i) * h
         << " s (" << (name != nullptr ? name : "?") << "): " << cv_message;
      std::free(name);
      RmsResult r = failure(RmsMethod::Simulation, Status::Diverged, os.str());
      r.reason = "cvode-failed";
      return r;
    }
    q = road.q_next;
    for (int j = 0; j < n; ++j)
      if (!(std::fabs(x[j]) <= o.blowup))  // also catches NaN
        return failure(
            RmsMethod::Simulation, Status::Diverged,
            divergence_message(model, j, x[j], static_cast<double>(i + 1) * h, static_cast<double>(P.transient) * h));
  }
  return finish_scalar(model, P, bsum);
}

}  // namespace isd::sim::detail
