/* isd/model.h — the compiled-model interface.
 *
 * Every model the analyses run on — the checked-in generated code in generated/, the hand-written
 * references in reference/, and networks compiled at run time into shared objects — is one
 * `isd_model` table of plain C function pointers. The simulator, the analyses and the optimiser
 * know a model only through this table: they never see how it was derived (no GiNaC here).
 *
 * Conventions (all arrays are row-major, all units SI):
 *   x  state vector, n_states entries (the states chosen by the derivation, see docs/derivation.md)
 *   u  inputs, n_inputs = ISD_N_INPUTS·max(n_roads, 1) + n_forces entries (isd_model_n_inputs()):
 *      per road i, u[3i] = q_i (its displacement), u[3i+1] = q̇_i, u[3i+2] = q̈_i; then one entry per
 *      force input (N). A table with n_roads = 0 (every single-road model) has one road: u = (q, q̇, q̈).
 *      `input_order` says the highest road derivative the dynamics actually use (0, 1 or 2).
 *   p  parameter vector, n_params entries, in the order of the network file's `param` lines.
 *   cache  n_cache parameter-only subexpressions (1/m1, c/b, …) filled by prepare(); the hot-path
 *      functions read it instead of p so they avoid divisions and repeated parameter arithmetic.
 *   y  outputs, n_outputs entries, in the order of the network file's `output` lines.
 *
 *   dx/dt = f(x, u; p)        rhs()
 *   y     = h(x, u; p)        outputs()
 *   A = ∂f/∂x, B = ∂f/∂u, C = ∂h/∂x, D = ∂h/∂u at x = 0, u = 0   linear()
 *
 * Hot-path functions return nothing and never throw; numerical trouble (a singular inertance
 * matrix for these parameters, say) is reported once, by prepare() returning a non-zero reason code.
 */
#ifndef ISD_MODEL_H
#define ISD_MODEL_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Version 2 appended the fused road kernels (simulate_road, simulate_road_batch); version 3 gave
 * simulate_road_batch per-member failure reporting (alive in/out, fail_step) and appended linear_p
 * (the parameter derivatives of the linearisation); version 4 appended the input metadata (several
 * roads with delays and tracks, white-noise force inputs); version 5 appended what the code was
 * compiled for (target, batch_lanes). Tables built for an older version are refused, and so are
 * run-time compiled objects of an older version. */
#define ISD_MODEL_ABI_VERSION 5
#define ISD_N_INPUTS 3

/* The widest vector extension the including translation unit is compiled for, as
 * isd_model::target names it (from the compiler's predefined macros, i.e. its -march). */
#if defined(__AVX512F__)
#define ISD_COMPILED_TARGET "avx512"
#elif defined(__AVX2__)
#define ISD_COMPILED_TARGET "avx2"
#elif defined(__AVX__)
#define ISD_COMPILED_TARGET "avx"
#elif defined(__SSE4_2__)
#define ISD_COMPILED_TARGET "sse4.2"
#elif defined(__SSE2__)
#define ISD_COMPILED_TARGET "sse2"
#else
#define ISD_COMPILED_TARGET "other"
#endif

/* Name of the symbol a run-time compiled shared object exports: `const isd_model* isd_model_entry(void)`. */
#define ISD_MODEL_ENTRY_SYMBOL "isd_model_entry"

typedef struct isd_model {
  int abi_version;         /* ISD_MODEL_ABI_VERSION */
  const char* name;        /* the network's name */
  const char* source_hash; /* hash of the derived model the code came from ("" for hand-written) */

  int n_states;
  int n_params;
  int n_outputs;
  int n_cache;

  const char* const* state_names;  /* n_states, e.g. "x_body", "v_body", "v_bd" */
  const char* const* param_names;  /* n_params */
  const char* const* output_names; /* n_outputs */
  const double* param_default;     /* n_params */
  const double* param_lo;          /* n_params; NaN where the parameter has no bounds */
  const double* param_hi;          /* n_params; NaN where the parameter has no bounds */

  /* Highest road derivative the dynamics use (0: q only, 1: also q̇, 2: also q̈). */
  int input_order;
  /* Per output, the highest road derivative it uses directly (-1: none). */
  const int* output_input_order;
  /* 1 if f or h is nonlinear in x (e.g. a cubic spring), 2 if moreover it calls abs, sign, min or
     max of x (a kink or a jump: docs/analysis.md), else 0. */
  int is_nonlinear;

  /* Fill cache from p. Returns 0, or k > 0 meaning reasons[k-1] explains why p is not admissible
   * (e.g. "inertance matrix is singular: m1*b = 0"). */
  int (*prepare)(const double* p, double* cache);
  int n_reasons;
  const char* const* reasons;

  /* dxdt = f(x, u). */
  void (*rhs)(const double* cache, const double* x, const double* u, double* dxdt);
  /* y = h(x, u). */
  void (*outputs)(const double* cache, const double* x, const double* u, double* y);

  /* Jacobians at (x, u; p), row-major (nu = isd_model_n_inputs()). jac_x: n_states × n_states,
   * jac_u: n_states × nu, jac_p: n_states × n_params, out_jac_x: n_outputs × n_states,
   * out_jac_u: n_outputs × nu. */
  void (*jac_x)(const double* p, const double* cache, const double* x, const double* u, double* J);
  void (*jac_u)(const double* p, const double* cache, const double* x, const double* u, double* J);
  void (*jac_p)(const double* p, const double* cache, const double* x, const double* u, double* J);
  void (*out_jac_x)(const double* p, const double* cache, const double* x, const double* u, double* J);
  void (*out_jac_u)(const double* p, const double* cache, const double* x, const double* u, double* J);

  /* Linearisation about x = 0, u = 0: A (n×n), B (n×nu), C (ny×n), D (ny×nu). */
  void (*linear)(const double* p, const double* cache, double* A, double* B, double* C, double* D);

  /* Batched forms over `count` independent parameter sets / trajectories, structure of arrays:
   * cache[k*count + i], x[j*count + i], u[m*count + i], dxdt[j*count + i], y[o*count + i]. */
  void (*rhs_batch)(size_t count, const double* cache, const double* x, const double* u, double* dxdt);
  void (*outputs_batch)(size_t count, const double* cache, const double* x, const double* u, double* y);

  /* ---- Fused road kernels (ABI 2; optional: NULL means "not provided", use the generic loop). ----
   *
   * Single-road models only (n_roads = 0): NULL in a table with several inputs.
   * `steps` RK4 steps of the augmented system z = [x; q] under the held-noise road
   *   q̇ = −a q + g w_k on step k (w_k = w[k], already scaled to N(0, 1/dt)),
   *   ẋ = f(x, u),  u = (q, q̇, 0) at each RK4 stage (q̇ = −a q_stage + g w_k),
   * with exactly the arithmetic of the generic simulator (sim/src/road_step.hpp, analysis.cpp):
   *   stage values q₁ = q, q₂ = q + h/2·q̇₁, q₃ = q + h/2·q̇₂, q₄ = q + h·q̇₃, x likewise with f,
   *   z ← z + h/6 (k₁ + 2k₂ + 2k₃ + k₄).
   * Recording: when sum_y and sum_y2 are both non-NULL, y = h(x, u₁) is evaluated at the START of
   * every step (before the update) and sum_y[o] += y_o, sum_y2[o] += y_o² in step order (so the sums
   * are bit-identical to a loop that adds one step at a time). Both NULL: outputs are not evaluated
   * (the transient). input_order 2 models are never passed here (q̈ is undefined under this road).
   * Divergence: after each step every state and q must be finite with |·| <= blowup.
   * Returns the number of steps completed, `steps` on success; r < steps means step r (0-based)
   * left the bounds, and z / x hold the offending state after that step (for the caller's message).
   * Hot path: never throws, never allocates. */

  /* Scalar: cache[n_cache]; z[n_states + 1] = x then q, in/out; sum_y, sum_y2 [n_outputs] or NULL. */
  size_t (*simulate_road)(const double* cache, double* z, const double* w, size_t steps, double dt, double a, double g,
                          double blowup, double* sum_y, double* sum_y2);

  /* Batched over `count` parameter sets on ONE road (common random numbers), structure of arrays:
   * cache[k*count + i], x[j*count + i], sum_y / sum_y2 [o*count + i] (or both NULL); *q is the
   * shared road state, in/out. alive[i] != 0 marks members still simulated (in/out). Every member
   * is advanced by the same arithmetic whatever its position, so its result does not depend on
   * `count` or on which other members share the call (results are identical for any split of a
   * population into calls or threads). A member that leaves the bounds on step r (0-based, counted
   * from this call's w) gets alive[i] = 0 and fail_step[i] = r, and its row of x holds its state
   * after that step; the others go on. Members dead on entry are not simulated: their rows of x
   * and of the sums are left untouched. Returns `steps`, or r < steps when the road state q itself
   * left the bounds on step r (then nothing after step r is meaningful).
   * (ABI 3: the members' failures are handled inside the kernel; ABI 2 returned at the first.) */
  size_t (*simulate_road_batch)(size_t count, const double* cache, double* x, double* q, const double* w, size_t steps,
                                double dt, double a, double g, double blowup, unsigned char* alive, size_t* fail_step,
                                double* sum_y, double* sum_y2);

  /* ---- Parameter derivatives of the linearisation (ABI 3; optional: NULL means "not provided"). ----
   *
   * The derivatives of linear()'s A, B, C, D with respect to every parameter, at p (cache filled by
   * prepare(p)), each parameter's matrix stored after the previous one's, row-major within:
   *   dA[k*n*n + i*n + j]   = ∂A_ij/∂p_k     (n = n_states;   n_params × n × n)
   *   dB[k*n*nu + i*nu + m] = ∂B_im/∂p_k     (n_params × n × nu)
   *   dC[k*ny*n + o*n + j]  = ∂C_oj/∂p_k     (ny = n_outputs; n_params × ny × n)
   *   dD[k*ny*nu + o*nu + m] = ∂D_om/∂p_k    (n_params × ny × nu)
   * Every entry is written (zeros included). The covariance analysis uses it for exact RMS
   * sensitivities (sim::rms_covariance_gradient). Hot-path rules: never throws, never allocates. */
  void (*linear_p)(const double* p, const double* cache, double* dA, double* dB, double* dC, double* dD);

  /* ---- Inputs (ABI 4). All zero / NULL in a single-road table: one road, u = (q, q̇, q̈). ----
   * Otherwise (several roads, a delay, or a force input): n_roads >= 1 roads, road i at node
   * road_nodes[i] sees the profile of track road_track[i] (0 … n_tracks−1, names track_names)
   * delayed by τ_i = road_delays(p, speed)[i] seconds; the tracks are independent profiles of the
   * same road class. Force input k (force_names[k], on node force_nodes[k]) is white noise of
   * two-sided intensity force_intensities(p)[k] in N²·s. */
  int n_roads;
  const char* const* road_nodes; /* n_roads */
  const int* road_track;         /* n_roads */
  int n_tracks;
  const char* const* track_names; /* n_tracks */
  int n_forces;
  const char* const* force_names; /* n_forces */
  const char* const* force_nodes; /* n_forces */
  /* tau[n_roads] from p and the vehicle speed (m/s). */
  void (*road_delays)(const double* p, double speed, double* tau);
  /* intensity[n_forces] from p. */
  void (*force_intensities)(const double* p, double* intensity);

  /* ---- What the code was compiled for (ABI 5). ---- */
  /* The widest instruction set the compiler targeted ("avx512", "avx2", "avx", "sse4.2", "sse2" or "other"),
   * from its predefined macros: the build's -march for built-in tables, the run-time compiler's
   * for compiled ones; NULL or "" when unknown (hand-written tables may leave it so). */
  const char* target;
  /* Members a block of simulate_road_batch advances together in vector registers (chosen per
   * target: one register of doubles per value); 0 without a fused batch kernel. */
  int batch_lanes;
} isd_model;

/* Number of entries of u: 3 per road (one road when n_roads is 0), then one per force input. */
static inline int isd_model_n_inputs(const isd_model* m) {
  return ISD_N_INPUTS * (m->n_roads > 0 ? m->n_roads : 1) + m->n_forces;
}

/* Signature of the entry point exported by run-time compiled models. */
typedef const isd_model* (*isd_model_entry_fn)(void);

#ifdef __cplusplus
}
#endif

#endif /* ISD_MODEL_H */
