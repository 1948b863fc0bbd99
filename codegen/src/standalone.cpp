// The files and the command that build emitted code outside the project (isd/codegen/standalone.h).
#include "isd/codegen/standalone.h"

namespace isd::codegen {
namespace detail {
extern const char* const kModelHeaderText;  // model_h_text.cpp, configured from core/include/isd/model.h
}

const char* model_abi_header_text() { return detail::kModelHeaderText; }

std::vector<std::pair<std::string, std::string>> standalone_files(const EmittedCode& code) {
  // The name is an identifier (emit_model checked it), so it is safe in CMake and shell text.
  const std::string lib = "isd_model_" + code.name;
  const std::string cmake =
      "# Builds the emitted model " + code.name +
      " on its own: `cmake -S . -B build && cmake --build build`.\n"
      "# Written by `isd codegen`; the code needs only a C++17 compiler and isd/model.h (beside this file).\n"
      "cmake_minimum_required(VERSION 3.16)\n"
      "project(" +
      lib +
      " LANGUAGES CXX)\n"
      "add_library(" +
      lib + " " + code.source_file +
      ")\n"
      "target_include_directories(" +
      lib +
      " PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})\n"
      "target_compile_features(" +
      lib +
      " PUBLIC cxx_std_17)\n"
      "set_target_properties(" +
      lib +
      " PROPERTIES POSITION_INDEPENDENT_CODE ON)\n"
      "# The flags isd compiles its own models with (no errno from math functions: the hot path branches on nothing).\n"
      "target_compile_options(" +
      lib + " PRIVATE -O3 -fno-math-errno)\n";
  return {{code.header_file, code.header},
          {code.source_file, code.source},
          {"isd/model.h", detail::kModelHeaderText},
          {"CMakeLists.txt", cmake}};
}

std::string standalone_compile_command(const EmittedCode& code, const std::string& dir) {
  return "c++ -std=c++17 -O3 -fno-math-errno -fPIC -shared -I " + dir + " " + dir + "/" + code.source_file + " -o lib" +
         code.name + ".so";
}

}  // namespace isd::codegen
