# codegen tests. unit: the emitter on hand-built models (compiled through the loader) and the
# checked-in generated/ models against GiNaC and the hand-written references; integration: the
# run-time loader and its cache; freshness: generated/ is what the current generator writes.
function(isd_codegen_test name label)
  add_executable(codegen_${name} ${name}.cpp)
  target_link_libraries(codegen_${name} PRIVATE isd_loader isd_codegen isd_warnings GTest::gtest_main ${ARGN})
  gtest_discover_tests(codegen_${name} PROPERTIES LABELS "${label}" DISCOVERY_TIMEOUT 60
    ENVIRONMENT "ISD_NETWORKS_DIR=${ISD_NETWORKS_DIR}")
endfunction()

isd_codegen_test(test_emit unit)
isd_codegen_test(test_networks unit isd_generated isd_reference)
isd_codegen_test(test_jit integration isd_generated)

add_test(NAME codegen_freshness COMMAND ${CMAKE_COMMAND}
  -DGENERATOR=$<TARGET_FILE:isd-codegen> -DNETWORKS=${ISD_NETWORKS_DIR}
  -DCHECKED_IN=${PROJECT_SOURCE_DIR}/generated -DOUT=${CMAKE_CURRENT_BINARY_DIR}/fresh
  "-DMODELS=${ISD_SHIPPED_NETWORKS}" -P ${CMAKE_CURRENT_SOURCE_DIR}/freshness.cmake)
set_tests_properties(codegen_freshness PROPERTIES LABELS "freshness" TIMEOUT 120)
isd_codegen_test(test_linear_p unit isd_generated isd_sim)
isd_codegen_test(test_cache_trust integration)
isd_codegen_test(test_user_text integration)
isd_codegen_test(test_emission_cache integration)
# Non-smooth force laws end to end (emitter, linearisation, equivalent linearisation, simulation).
isd_codegen_test(test_nonsmooth unit isd_sim Eigen3::Eigen)
target_compile_definitions(codegen_test_nonsmooth PRIVATE ISD_NETWORKS_DIR="${ISD_NETWORKS_DIR}")
# The generator fingerprint covers the emitter (codegen/CMakeLists.txt, docs/codegen.md): a program
# that calls only emit_network_file() is linked with a map, and every project object it pulls in
# and every header the listed files include must be in the fingerprint's list.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_executable(codegen_fingerprint_probe fingerprint/probe.cpp)
target_link_libraries(codegen_fingerprint_probe PRIVATE isd_codegen isd_warnings)
target_link_options(codegen_fingerprint_probe PRIVATE "LINKER:-Map=${CMAKE_CURRENT_BINARY_DIR}/fingerprint_probe.map")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generator_sources.txt "${ISD_GENERATOR_SOURCES}")
add_test(NAME codegen_fingerprint_covers_the_emitter
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/fingerprint/check_fingerprint.py
          --map ${CMAKE_CURRENT_BINARY_DIR}/fingerprint_probe.map --root ${PROJECT_SOURCE_DIR}
          --list ${CMAKE_CURRENT_BINARY_DIR}/generator_sources.txt)
set_tests_properties(codegen_fingerprint_covers_the_emitter PROPERTIES LABELS "unit")
# The probe runs too: the path the map describes is the emitter's.
add_test(NAME codegen_fingerprint_probe_emits COMMAND codegen_fingerprint_probe ${ISD_NETWORKS_DIR}/passive.isd)
set_tests_properties(codegen_fingerprint_probe_emits PROPERTIES LABELS "unit")
# Linear answers without a compiler (docs/codegen.md): the tape and the interpreted table against
# closed forms, GiNaC and the built-in tables; and against a run-time compiled table of every
# shipped network and example (slow: one compile each).
isd_codegen_test(test_interpreted unit isd_generated isd_sim)
target_compile_definitions(codegen_test_interpreted PRIVATE ISD_NETWORKS_DIR="${ISD_NETWORKS_DIR}"
  ISD_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
isd_codegen_test(test_interpreted_compiled slow isd_sim)
target_compile_definitions(codegen_test_interpreted_compiled PRIVATE ISD_NETWORKS_DIR="${ISD_NETWORKS_DIR}"
  ISD_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
# The M-form route's emitted code; the 20-storey building's emission and compile take a minute.
isd_codegen_test(test_implicit unit isd_synth)
add_executable(codegen_slow_implicit_building slow_implicit_building.cpp)
target_link_libraries(codegen_slow_implicit_building PRIVATE isd_loader isd_codegen isd_synth isd_warnings GTest::gtest_main)
gtest_discover_tests(codegen_slow_implicit_building PROPERTIES LABELS "slow" DISCOVERY_TIMEOUT 60 TIMEOUT 900)
