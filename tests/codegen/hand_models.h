// Hand-built DerivedModels: the emitter's tests do not depend on synth's derive(), and these models
// exercise what the shipped networks do not (functions, division by a state expression, sqrt).
#pragma once

#include "isd/synth/derive.h"

#include <cmath>
#include <limits>

namespace isd::codegen::test {

inline void add_param(isd::synth::DerivedModel& m, const char* name, double value, double lo = NAN, double hi = NAN) {
  m.param_names.push_back(name);
  m.params.emplace_back(name);
  m.param_default.push_back(value);
  m.param_lo.push_back(lo);
  m.param_hi.push_back(hi);
}

inline void add_state(isd::synth::DerivedModel& m, const char* name) {
  m.state_names.push_back(name);
  m.states.emplace_back(name);
}

/// The series ISD quarter car written out by hand (body, wheel, massless node between inerter and damper).
inline isd::synth::DerivedModel series_isd_by_hand() {
  using GiNaC::ex;
  isd::synth::DerivedModel m;
  m.name = "series_isd";
  m.file = "hand/series_isd.isd";
  add_param(m, "m1", 320);
  add_param(m, "m2", 45);
  add_param(m, "k2", 190000);
  add_param(m, "k1", 17706, 0, 30000);
  add_param(m, "b", 298.64, 0, 300);
  add_param(m, "c", 1297, 0, 3000);
  add_param(m, "eps", 0, 0, 1);
  add_param(m, "k3", 0, 0, 300);
  for (const char* s : {"x_body", "v_body", "x_wheel", "v_wheel", "v_mid"}) add_state(m, s);
  const auto& p = m.params;
  const auto& x = m.states;
  const ex m1 = p[0], m2 = p[1], k2 = p[2], k1 = p[3], b = p[4], c = p[5], eps = p[6], k3 = p[7];
  const ex d = x[0] - x[2];
  const ex Fs = k1 * d + eps * k3 * GiNaC::pow(d, 3);
  const ex Fc = c * (x[4] - x[3]);
  const ex a1 = (-Fs - Fc) / m1;
  m.rhs = {x[1], a1, x[3], (Fs + Fc - k2 * (x[2] - m.inputs[0])) / m2, a1 - Fc / b};
  m.output_names = {"BA", "SWS", "DTL"};
  m.outputs = {a1, d, k2 * (x[2] - m.inputs[0])};
  m.input_order = 0;
  m.output_input_order = {-1, -1, 0};
  m.nonlinear = true;
  m.conditions = {{m1, "the sprung mass m1 is zero"},
                  {m2, "the unsprung mass m2 is zero"},
                  {b * m1 * m2, "inertance matrix is singular (det = b*m1*m2)"}};
  return m;
}

/// A mass on a tyre spring with a saturating damper c·tanh(v/v0) + c2·v³ and a softening spring
/// k·x/(1 + (x/x0)²) to ground; outputs use sqrt and exp. Not a network the parser must accept —
/// a printer workout.
inline isd::synth::DerivedModel saturating_damper_by_hand() {
  using GiNaC::ex;
  isd::synth::DerivedModel m;
  m.name = "saturating_damper";
  m.file = "saturating_damper.isd";
  add_param(m, "m", 300);
  add_param(m, "k", 15000, 0, 30000);
  add_param(m, "c", 900, 0, 3000);
  add_param(m, "v0", 0.3);
  add_param(m, "c2", 50);
  add_param(m, "x0", 0.08);
  add_param(m, "kt", 180000);
  add_state(m, "x_body");
  add_state(m, "v_body");
  const auto& p = m.params;
  const ex M = p[0], k = p[1], c = p[2], v0 = p[3], c2 = p[4], x0 = p[5], kt = p[6];
  const ex x = m.states[0], v = m.states[1], q = m.inputs[0], qd = m.inputs[1];
  const ex Fd = c * GiNaC::tanh((v - qd) / v0) + c2 * GiNaC::pow(v - qd, 3);
  const ex Fk = k * x / (1 + GiNaC::pow(x / x0, 2));
  const ex a = (-Fd - Fk - kt * (x - q)) / M;
  m.rhs = {v, a};
  m.output_names = {"BA", "stretch", "soft"};
  m.outputs = {a, x0 * GiNaC::sqrt(1 + GiNaC::pow(x / x0, 2)), GiNaC::exp(-GiNaC::pow(x, 2) / (x0 * x0)) * Fd};
  m.input_order = 1;
  m.output_input_order = {1, -1, 1};
  m.nonlinear = true;
  m.conditions = {{M, "the mass m is zero"},
                  {v0, "the damper's saturation speed v0 is zero"},
                  {x0, "the spring's softening length x0 is zero"}};
  return m;
}

}  // namespace isd::codegen::test
