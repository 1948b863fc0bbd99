// isd-codegen NET.isd -o DIR: write DIR/NAME.h and DIR/NAME.cpp, the specialised C++ for a network.
// Exit status: 0 success, 2 bad usage or a bad network file, 1 anything else. Files are written to a
// temporary name and renamed, so a failure leaves nothing partial behind.
#include "isd/codegen/emit_network.h"
#include "isd/synth/network.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

namespace {

void write_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out.flush()) throw std::runtime_error("cannot write " + tmp.string());
  }
  std::filesystem::rename(tmp, path);
}

int usage() {
  std::cerr << "usage: isd-codegen NETWORK.isd -o DIR [--entry]\n"
               "  writes DIR/NAME.h and DIR/NAME.cpp; --entry also defines isd_model_entry() for a shared object\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string input, outdir;
  isd::codegen::EmitOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-o" && i + 1 < argc) {
      outdir = argv[++i];
    } else if (a == "--entry") {
      options.shared_object_entry = true;
    } else if (a == "-h" || a == "--help") {
      usage();
      return 0;
    } else if (!a.empty() && a[0] != '-' && input.empty()) {
      input = a;
    } else {
      return usage();
    }
  }
  if (input.empty() || outdir.empty()) return usage();
  try {
    const isd::codegen::EmittedCode code = isd::codegen::emit_network_file(input, options);
    std::filesystem::create_directories(outdir);
    write_atomically(std::filesystem::path(outdir) / code.header_file, code.header);
    write_atomically(std::filesystem::path(outdir) / code.source_file, code.source);
    return 0;
  } catch (const isd::synth::Error& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "isd-codegen: " << input << ": error: " << e.what() << "\n";
    return 1;
  }
}
