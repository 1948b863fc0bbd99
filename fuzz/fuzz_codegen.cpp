// fuzz/fuzz_codegen.cpp — libFuzzer target: user text through the emitter. The input is split at NUL
// bytes into a file name, a network name, names for the states, parameters and outputs, a reason and
// a force law. The emitted code must differ from that of the same model with benign text only inside
// string literals and comments, in the whitelist's form (tests/codegen/emitted_text_check.h, the
// check test_user_text.cpp runs on seeded random inputs); a hostile network name must be refused
// with std::invalid_argument. Any violation aborts (a crash for libFuzzer).
#include "../tests/codegen/emitted_text_check.h"
#include "isd/codegen/emit.h"
#include "isd/codegen/emit_network.h"
#include "isd/codegen/user_text.h"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using isd::codegen::EmittedCode;
using isd::codegen::test::emitted_text_violation;

void require_same_but_text(const EmittedCode& hostile, const EmittedCode& benign) {
  for (const auto& [h, b] : {std::pair{&hostile.source, &benign.source}, std::pair{&hostile.header, &benign.header}}) {
    const std::string why = emitted_text_violation(*h, *b);
    if (!why.empty()) {
      std::fprintf(stderr, "fuzz_codegen: %s\n", why.c_str());
      std::abort();
    }
  }
}

bool identifier(const std::string& s) {
  try {
    (void)isd::codegen::emit_user_text(s, isd::codegen::UserText::Identifier);
    return true;
  } catch (const std::invalid_argument&) {
    return false;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<std::string> field(1);
  for (size_t i = 0; i < size; ++i) {
    if (data[i] == 0 && field.size() < 8)
      field.emplace_back();
    else
      field.back() += static_cast<char>(data[i]);
  }
  field.resize(8);
  const std::string& file = field[0];
  const std::string& network_name = field[1];
  const std::vector<std::string> names(field.begin() + 2, field.begin() + 7);
  const std::string& law = field[7];

  // Hostile names and file name in a hand-built model.
  static const isd::synth::DerivedModel benign_dm =
      isd::codegen::test::tiny_model({"a", "b", "c", "d", "e"}, "benign.isd");
  static const EmittedCode benign = isd::codegen::emit_model(benign_dm);
  isd::synth::DerivedModel dm = isd::codegen::test::tiny_model(names, file);
  require_same_but_text(isd::codegen::emit_model(dm), benign);
  dm.name = network_name;
  if (identifier(network_name)) {
    isd::synth::DerivedModel same = benign_dm;
    same.name = network_name;
    require_same_but_text(isd::codegen::emit_model(dm), isd::codegen::emit_model(same));
  } else {
    try {
      (void)isd::codegen::emit_model(dm);
      std::abort();  // a name that is not an identifier was emitted
    } catch (const std::invalid_argument&) {
    }
  }

  // A fuzzed force law in a parsed network, emitted under the benign and the hostile file name.
  const std::string text = "network fuzz_law\nparam k = 2\nparam m = 1\nmass body top m\nspring s top road F = " + law +
                           "\nroad road\noutput SWS = disp(top)\n";
  isd::synth::DerivedModel parsed;
  EmittedCode from_text;
  try {
    from_text = isd::codegen::emit_network_text(text, "benign.isd", {}, nullptr, &parsed);
  } catch (const std::exception&) {
    return 0;  // not a network the reader or the derivation takes (their own fuzz target checks how)
  }
  parsed.file = file;
  require_same_but_text(isd::codegen::emit_model(parsed), from_text);
  return 0;
}
