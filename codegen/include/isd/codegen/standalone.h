// isd/codegen/standalone.h — everything a user needs to build emitted code outside this project.
//
// `isd codegen NET -o DIR` writes these files: NAME.h and NAME.cpp (the emitted model), isd/model.h
// (the model ABI they implement, the same text this isd was built with) and a CMakeLists.txt that
// builds them as a library `isd_model_NAME`; the compile command for a plain shared object is
// printed too. Nothing else is needed: emitted code uses only the C++17 standard library.
#pragma once

#include "isd/codegen/emit.h"

#include <string>
#include <utility>
#include <vector>

namespace isd::codegen {

/// The text of core/include/isd/model.h this isd was built with (the ABI emitted code implements).
const char* model_abi_header_text();

/// The files of a standalone build of `code`, as (relative path, text) pairs: NAME.h, NAME.cpp,
/// isd/model.h and CMakeLists.txt.
std::vector<std::pair<std::string, std::string>> standalone_files(const EmittedCode& code);

/// One compile command that builds `code` in DIR into a shared object libNAME.so, e.g.
/// `c++ -std=c++17 -O3 -fno-math-errno -fPIC -shared -I DIR DIR/NAME.cpp -o libNAME.so`.
std::string standalone_compile_command(const EmittedCode& code, const std::string& dir);

}  // namespace isd::codegen
