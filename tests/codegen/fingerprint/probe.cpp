// The emitter's whole path in one call: linked with a map file, it shows which objects of
// libisd_codegen.a and libisd_synth.a emission pulls in (check_fingerprint.py compares them with the
// generator fingerprint's file list, codegen/CMakeLists.txt).
#include "isd/codegen/emit_network.h"

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s NETWORK.isd\n", argv[0]);
    return 2;
  }
  return isd::codegen::emit_network_file(argv[1]).source.empty() ? 1 : 0;
}
