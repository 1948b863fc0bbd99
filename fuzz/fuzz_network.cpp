// fuzz/fuzz_network.cpp — libFuzzer target: arbitrary bytes through the parser and, when they parse,
// through the derivation and a port admittance. isd::synth::Error is the only acceptable failure;
// any other exception, a crash, a sanitizer report or a hang is a bug (and becomes a regression
// test in tests/synth/test_regressions.cpp).
#include "isd/synth/derive.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

// Every message must name the file it is about: "fuzz.isd:LINE:COL: error: ..." or "fuzz.isd: error: ...".
void check_message(const isd::synth::Error& e) {
  const char* w = e.what();
  if (std::strncmp(w, "fuzz.isd:", 9) != 0 || std::strstr(w, "error: ") == nullptr) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  isd::synth::Network net;
  try {
    net = isd::synth::parse_network(text, "fuzz.isd");
  } catch (const isd::synth::Error& e) {
    check_message(e);
    return 0;
  }
  try {
    (void)isd::synth::derive(net);
  } catch (const isd::synth::Error& e) {
    check_message(e);
  }
  if (net.nodes.size() >= 2) {
    try {
      const GiNaC::symbol s("s");
      (void)isd::synth::admittance(net, net.nodes.front(), net.nodes.back(), s);
    } catch (const isd::synth::Error& e) {
      check_message(e);
    }
  }
  return 0;
}
