# libFuzzer targets (preset `fuzz`, clang only): run them with fuzz/run.sh SECONDS.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ISD_BUILD_FUZZ needs clang with libFuzzer: use the 'fuzz' preset (cmake --preset fuzz)")
endif()
set(ISD_FUZZ_SANITIZERS address,undefined)
# The libraries under test need coverage instrumentation and the sanitizers too, or libFuzzer would
# be blind inside the parser, the derivation and the emitter. The `fuzz` preset gives the whole of its
# own build tree (build-fuzz/) those flags (-fsanitize=fuzzer-no-link,address,undefined), so nothing
# here changes another target's flags; the fuzz programs only add libFuzzer's main.

add_executable(fuzz_network fuzz_network.cpp)
target_compile_options(fuzz_network PRIVATE -fsanitize=fuzzer,${ISD_FUZZ_SANITIZERS} -fno-omit-frame-pointer)
target_link_options(fuzz_network PRIVATE -fsanitize=fuzzer,${ISD_FUZZ_SANITIZERS})
target_link_libraries(fuzz_network PRIVATE isd_synth isd_warnings)

# Several virtual files through `use`, `slot` (filled as --fill does) and `baseline`: fuzz_compose.cpp.
add_executable(fuzz_compose fuzz_compose.cpp)
target_compile_options(fuzz_compose PRIVATE -fsanitize=fuzzer,${ISD_FUZZ_SANITIZERS} -fno-omit-frame-pointer)
target_link_options(fuzz_compose PRIVATE -fsanitize=fuzzer,${ISD_FUZZ_SANITIZERS})
target_link_libraries(fuzz_compose PRIVATE isd_synth isd_warnings)

# User text (file, network and element names, force laws) through the emitter: fuzz_codegen.cpp.
add_executable(fuzz_codegen fuzz_codegen.cpp)
target_compile_options(fuzz_codegen PRIVATE -fsanitize=fuzzer,${ISD_FUZZ_SANITIZERS} -fno-omit-frame-pointer)
target_link_options(fuzz_codegen PRIVATE -fsanitize=fuzzer,${ISD_FUZZ_SANITIZERS})
target_link_libraries(fuzz_codegen PRIVATE isd_codegen isd_warnings)

# Checkpoint files (docs/scale-out.md): every line validated, never an uncaught exception.
add_executable(fuzz_checkpoint fuzz_checkpoint.cpp)
target_compile_options(fuzz_checkpoint PRIVATE -fsanitize=fuzzer,${ISD_FUZZ_SANITIZERS} -fno-omit-frame-pointer)
target_link_options(fuzz_checkpoint PRIVATE -fsanitize=fuzzer,${ISD_FUZZ_SANITIZERS})
target_link_libraries(fuzz_checkpoint PRIVATE isd_distrib isd_warnings)
