# codegen: the emitter (DerivedModel → plain C++), the isd-codegen tool, and the run-time loader
# (compile a user's network into a shared object, cache it, dlopen it). See docs/codegen.md.

# The emitter turns synth's DerivedModel into C++ text; it is unit-tested on hand-made DerivedModels
# independently of derive(). It reaches synth through its link to isd_synth, which also gives it
# emit_network_file() (isd/codegen/emit_network.h): parse → derive → emit in one call, for everything
# that starts from a network file (the CLI, the isd-codegen tool, the loader, the tests).
# model.h is embedded in the emitter so that a run-time compile or a standalone build (`isd codegen`)
# needs no source tree.
set(ISD_MODEL_H "${PROJECT_SOURCE_DIR}/core/include/isd/model.h")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${ISD_MODEL_H}")
file(READ "${ISD_MODEL_H}" ISD_MODEL_H_TEXT)
configure_file(src/model_h_text.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/model_h_text.cpp" @ONLY)

isd_library(codegen SOURCES src/expr.cpp src/emit.cpp src/hash.cpp src/hoist.cpp src/road_kernels.cpp src/linear_p.cpp
  src/implicit.cpp src/user_text.cpp src/emit_network.cpp src/standalone.cpp "${CMAKE_CURRENT_BINARY_DIR}/model_h_text.cpp")
target_link_libraries(isd_codegen PUBLIC isd_synth isd_core PkgConfig::GINAC PRIVATE isd_warnings)

# The cache records each object's SHA-256 (OpenSSL's EVP) and checks it before loading.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
# The emission cache (src/emission_cache.h) keys entries by the generator's fingerprint, a digest made
# at build time of exactly what the emitted code depends on, and nothing else, so that editing an
# unrelated file (a realisation method, the loader, a comment in the CLI) keeps every user's cache:
#  - the emitter: the sources of isd_codegen that emit_network_file() links (the standalone build's
#    files and model_h_text are not on that path) and the headers they include;
#  - what it emits from: synth's parser, composition and derivation (the objects of libisd_synth.a
#    that emit_network_file() pulls in at link time) and their headers;
#  - the model ABI the emitted code is compiled against (core/include/isd/model.h);
#  - the entry format itself (emission_cache.h/.cpp).
# synth's admittance.cpp, canonical.cpp, chain.cpp and parse_admittance.cpp, support/ (file reading
# only) and the loader's own sources are deliberately outside. The CTest
# codegen_fingerprint_covers_the_emitter (tests/codegen) links emit_network_file() and fails when an
# object it pulls in, or a project header one of these files includes, is missing from this list.
set(ISD_GENERATOR_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/emit.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/emit_network.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/expr.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/hash.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/hoist.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/linear_p.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/implicit.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/road_kernels.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/user_text.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/emit_internal.hpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/emission_cache.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/emission_cache.h
  ${CMAKE_CURRENT_SOURCE_DIR}/include/isd/codegen/emit.h ${CMAKE_CURRENT_SOURCE_DIR}/include/isd/codegen/emit_network.h
  ${CMAKE_CURRENT_SOURCE_DIR}/include/isd/codegen/expr.h ${CMAKE_CURRENT_SOURCE_DIR}/include/isd/codegen/user_text.h
  ${PROJECT_SOURCE_DIR}/core/include/isd/model.h)
foreach(f IN ITEMS admittance_element.cpp admittance_element.h bodies.cpp bodies.h compose.cpp compose_internal.h
                   derive.cpp derive_balances.cpp derive_internal.hpp derive_outputs.cpp derive_weights.cpp deriver.h
                   determinacy.cpp
                   expression.cpp expression.h fast_normal.cpp implicit.cpp
                   levers.cpp linearise.cpp network.cpp network_check.cpp network_compose.cpp
                   network_inputs.cpp network_limits.cpp network_limits.h network_model.cpp network_reader.h
                   network_weights.cpp weightings.cpp
                   nonsmooth.cpp nonsmooth.h print.cpp problem.cpp progress.cpp units.cpp units.h)
  list(APPEND ISD_GENERATOR_SOURCES ${PROJECT_SOURCE_DIR}/synth/src/${f})
endforeach()
foreach(f IN ITEMS compose.h derive.h derive_linear.h implicit.h inputs.h network.h problem.h progress.h weightings.h)
  list(APPEND ISD_GENERATOR_SOURCES ${PROJECT_SOURCE_DIR}/synth/include/isd/synth/${f})
endforeach()
set(ISD_GENERATOR_SOURCES ${ISD_GENERATOR_SOURCES} PARENT_SCOPE)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/fingerprint/generator_fingerprint.h
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/fingerprint/generator_fingerprint.h
          -DROOT=${PROJECT_SOURCE_DIR} "-DSOURCES=${ISD_GENERATOR_SOURCES}" -P ${CMAKE_CURRENT_SOURCE_DIR}/fingerprint.cmake
  DEPENDS ${ISD_GENERATOR_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/fingerprint.cmake
  COMMENT "Fingerprinting the generator's sources" VERBATIM)
isd_library(loader SOURCES src/loader.cpp src/user_object.cpp src/compile.cpp src/cache.cpp src/cache_admin.cpp
  src/compiler.cpp src/process.cpp src/emission_cache.cpp src/interpreted.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/fingerprint/generator_fingerprint.h)
target_include_directories(isd_loader PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/fingerprint)
target_link_libraries(isd_loader PUBLIC isd_codegen isd_synth PRIVATE isd_generated isd_support isd_warnings ${CMAKE_DL_LIBS}
  Threads::Threads OpenSSL::Crypto)
target_compile_definitions(isd_loader PRIVATE
  ISD_SOURCE_NETWORKS_DIR="${ISD_NETWORKS_DIR}"
  ISD_INSTALL_NETWORKS_DIR="${CMAKE_INSTALL_FULL_DATADIR}/isd/networks")

add_executable(isd-codegen tools/isd_codegen_main.cpp)
target_link_libraries(isd-codegen PRIVATE isd_codegen isd_warnings)

install(TARGETS isd-codegen RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
