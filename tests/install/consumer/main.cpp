// A user's program: derive a network given as a string, compile it at run time, compute its exact
// stationary RMS, and check it against the closed form of this one-degree-of-freedom case; then
// realise an admittance (isd::realise) and derive the realisation's admittance back.
#include "isd/codegen/emit.h"
#include "isd/codegen/loader.h"
#include "isd/realise/synthesis.h"
#include "isd/sim/analysis.h"
#include "isd/synth/derive.h"
#include "isd/synth/network.h"
#include "isd/synth/parse_admittance.h"

#include <cmath>
#include <cstdio>

int main() {
  // A mass on a spring to the road and a damper to the ground ("skyhook"). With the road filter
  // q' = -a q + g w, X/W = g k / ((s + a)(m s^2 + c s + k)) = b0 / (a3 s^3 + a2 s^2 + a1 s + a0), and
  // (1/2pi) Int |X/W|^2 dw = b0^2 a2 / (2 a0 (a1 a2 - a0 a3)).
  const char* text =
      "network skyhook\n"
      "param m = 100\nparam k = 10000\nparam c = 300\n"
      "mass body top m\n"
      "spring s top road k = k\n"
      "damper d top ground c = c\n"
      "road road\n"
      "output X = disp(top)\n";
  const isd::synth::Network net = isd::synth::parse_network(text, "skyhook.isd");
  const isd::synth::DerivedModel dm = isd::synth::derive(net);
  isd::codegen::EmitOptions eo;
  eo.shared_object_entry = true;
  const isd::Model model = isd::codegen::load_emitted(isd::codegen::emit_model(dm, eo));

  const isd::sim::RoadSpec road;  // class C, 20 m/s, f0 = 0.01 Hz, s = 1, n0 = 0.1 /m
  const isd::sim::RmsResult r = isd::sim::rms_covariance(model, model.defaults(), road);
  if (!r.ok()) {
    std::fprintf(stderr, "rms_covariance failed: %s\n", r.message.c_str());
    return 1;
  }
  const double pi = std::acos(-1.0), m = 100, k = 10000, c = 300;
  const double a = 2 * pi * 0.01, g = 2 * pi * 0.1 * std::sqrt(256e-6 * 20.0);
  const double a3 = m, a2 = c + a * m, a1 = k + a * c, a0 = a * k, b0 = g * k;
  const double exact = std::sqrt(b0 * b0 * a2 / (2 * a0 * (a1 * a2 - a0 * a3)));
  const double rel = std::fabs(r.rms[0] / exact - 1);
  std::printf("consumer: RMS X = %.12g m, closed form %.12g m, relative difference %.2e\n", r.rms[0], exact, rel);
  if (!(rel < 1e-9)) return 1;

  // The strut k ∥ (c — b) from its admittance, and its network's admittance by the derivation.
  const GiNaC::symbol s("s");
  const GiNaC::ex y = isd::synth::parse_admittance("2/s + 3*5*s/(3*s + 5)", {}, s);
  const isd::realise::Realisation strut = isd::realise::synthesize(y, s, isd::realise::SynthesisMethod::Auto);
  const isd::synth::Network one_port = isd::realise::realisation_network(strut);
  const bool back = (isd::synth::admittance(one_port, strut.port_a, strut.port_b, s) - y).normal().is_zero();
  std::printf("consumer: %s realisation in %zu elements, %s\n", strut.method.c_str(), strut.elements.size(),
              back ? "its admittance is Y" : "its admittance is NOT Y");
  return back && strut.elements.size() == 3 ? 0 : 1;
}
