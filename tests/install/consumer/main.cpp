// A user's program, built against the installed find_package(isd) through the public headers only:
//  1. derive a network given as a string, compile it at run time, compute its exact stationary RMS,
//     and check it against the closed form of this one-degree-of-freedom case;
//  2. load a shipped network by name (the installed networks/), compute its covariance RMS, and
//     check it against the frequency domain: RMS² = ∫ |H(j2πf)|² G_q(f) df over the linear
//     responses and the road's one-sided PSD;
//  3. realise admittances (synthesis): Y = k/s + c + b·s must come out as a spring, a damper and an
//     inerter of exactly those values, and a biquadratic's realisation, read back as a network, must
//     have exactly Y as its port admittance (synth::admittance, nodal analysis of the network); isd::realise.
#include "isd/codegen/emit.h"
#include "isd/codegen/loader.h"
#include "isd/sim/analysis.h"
#include "isd/sim/freq.h"
#include "isd/synth/derive.h"
#include "isd/synth/network.h"
#include "isd/realise/synthesis.h"

#include <cmath>
#include <complex>
#include <cstdio>
#include <string>
#include <vector>

namespace {

/// Step 2: the covariance RMS of the shipped quarter car `passive` against the frequency domain.
bool shipped_network_rms() {
  const isd::codegen::LoadedNetwork net = isd::codegen::load_network("passive");
  const std::vector<double> p = net.model.defaults();
  const isd::sim::RoadSpec road;
  const isd::sim::RmsResult r = isd::sim::rms_covariance(net.model, p, road);
  if (!r.ok()) {
    std::fprintf(stderr, "rms_covariance(passive) failed: %s\n", r.message.c_str());
    return false;
  }
  // Trapezoids in ln f over 1e-5 … 1e5 Hz, 2000 points a decade: the resonances (ζ ≈ 0.2) are
  // resolved far below the tolerance, and the tail above 1e5 Hz (|H| → a constant, G ∝ 1/f²) is
  // below 1e-5 of the variance.
  const int n = 20001;
  std::vector<double> f(n);
  for (int i = 0; i < n; ++i) f[i] = std::pow(10.0, -5.0 + 10.0 * i / (n - 1));
  const auto h = isd::sim::linear_response(net.model, p, f);
  const std::vector<std::string> names = net.model.output_names();
  bool ok = true;
  for (size_t o = 0; o < names.size(); ++o) {
    double var = 0;
    for (int i = 0; i + 1 < n; ++i) {
      const double g0 = std::norm(h[o][i]) * road.displacement_psd_one_sided(f[i]) * f[i];
      const double g1 = std::norm(h[o][i + 1]) * road.displacement_psd_one_sided(f[i + 1]) * f[i + 1];
      var += 0.5 * (g0 + g1) * std::log(f[i + 1] / f[i]);
    }
    const double rel = std::fabs(r.rms[o] / std::sqrt(var) - 1);
    std::printf("consumer: passive RMS %s = %.9g (covariance), %.9g (frequency domain), relative difference %.1e\n",
                names[o].c_str(), r.rms[o], std::sqrt(var), rel);
    ok = ok && rel < 1e-4;
  }
  return ok;
}

/// Step 3: synthesis through the public header.
bool synthesis() {
  using isd::realise::SynthesisMethod;
  const GiNaC::symbol s("s");
  // Y = 3000/s + 500 + 20 s: one spring, one damper, one inerter in parallel, values exact.
  const isd::realise::Realisation par = isd::realise::synthesize(3000 / s + 500 + 20 * s, s, SynthesisMethod::Auto);
  bool ok = par.elements.size() == 3;
  for (const isd::realise::SynthElement& e : par.elements) {
    const GiNaC::ex want = e.kind == "spring" ? GiNaC::ex(3000) : e.kind == "damper" ? GiNaC::ex(500) : GiNaC::ex(20);
    ok = ok && e.kind != "lever" && (e.value - want).is_zero();
  }
  std::printf("consumer: Y = 3000/s + 500 + 20 s realised by %s with %zu elements%s\n", par.method.c_str(),
              par.elements.size(), ok ? "" : " (WRONG: expected k = 3000, c = 500, b = 20)");
  // A biquadratic the methods realise differently; whichever the automatic choice is, the network
  // of its elements must have exactly Y as its admittance.
  const GiNaC::ex y = (1225 * s * s + 1392 * s + 320) / (1960 * s * s + 3000 * s + 448);
  const isd::realise::Realisation bq = isd::realise::synthesize(y, s, SynthesisMethod::Auto);
  bool has_lever = false;
  for (const isd::realise::SynthElement& e : bq.elements) has_lever = has_lever || e.kind == "lever";
  const GiNaC::ex back = has_lever
                             ? isd::realise::realisation_admittance(bq, s)
                             : isd::synth::admittance(isd::realise::realisation_network(bq), bq.port_a, bq.port_b, s);
  const bool exact = (back - y).normal().is_zero();
  std::printf("consumer: Y = %s realised by %s with %zu elements, admittance of the result %s\n",
              isd::synth::canonical_string(y).c_str(), bq.method.c_str(), bq.elements.size(),
              exact ? "equal to Y" : "DIFFERENT from Y");
  return ok && exact;
}

}  // namespace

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
  if (!shipped_network_rms()) return 1;
  return synthesis() ? 0 : 1;
}
