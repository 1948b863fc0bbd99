# One GoogleTest program per test_*.cpp file in this folder.
file(GLOB ISD_SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS ISD_SIM_TESTS)
  get_filename_component(name ${src} NAME_WE)
  add_executable(sim_${name} ${src})
  target_link_libraries(sim_${name} PRIVATE isd_sim isd_support isd_reference isd_generated isd_warnings GTest::gtest_main Eigen3::Eigen)
  gtest_discover_tests(sim_${name} PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)
endforeach()

# The literature's quarter car is not built in: this test compiles the shipped files at run time.
target_link_libraries(sim_test_h2_road PRIVATE isd_loader)
target_compile_definitions(sim_test_h2_road PRIVATE ISD_NETWORKS_DIR="${ISD_NETWORKS_DIR}"
                                                   ISD_TEST_NETWORKS_DIR="${PROJECT_SOURCE_DIR}/tests/networks")

# The exact reference of the trust checks (issue #13) solves the Kronecker system with GiNaC.
target_link_libraries(sim_test_rms_trust PRIVATE PkgConfig::GINAC)

# Several inputs (issue #16): the test networks of tests/networks, compiled at run time.
target_link_libraries(sim_test_inputs PRIVATE isd_loader)
target_compile_definitions(sim_test_inputs PRIVATE ISD_TEST_NETWORKS_DIR="${PROJECT_SOURCE_DIR}/tests/networks")

# The generator's sequence must not depend on which vector kernel runs (sim/src/normal.cpp): the
# pinned bits again with each narrower kernel forced.
foreach(kernel IN ITEMS baseline avx2)
  add_test(NAME NormalSource.PinnedBits.${kernel} COMMAND sim_test_normal --gtest_filter=NormalSource.PinnedBits)
  set_tests_properties(NormalSource.PinnedBits.${kernel} PROPERTIES LABELS "unit" ENVIRONMENT ISD_NORMAL_KERNEL=${kernel})
endforeach()

# 1.3·10^8 variates for the 5σ tail: label slow (the default and sanitizer test presets skip it).
add_executable(sim_slow_normal_tails slow_normal_tails.cpp)
target_link_libraries(sim_slow_normal_tails PRIVATE isd_sim isd_warnings GTest::gtest_main)
gtest_discover_tests(sim_slow_normal_tails PROPERTIES LABELS "slow" DISCOVERY_TIMEOUT 60 TIMEOUT 600)

# Freshness: the checked-in ziggurat tables are what scripts/ziggurat_tables.py writes (it needs
# python3-mpmath, scripts/install-deps.sh).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME ziggurat_tables_freshness
           COMMAND sh -c "\"$0\" \"$1\" | diff -u \"$2\" -" ${Python3_EXECUTABLE}
                   ${PROJECT_SOURCE_DIR}/scripts/ziggurat_tables.py ${PROJECT_SOURCE_DIR}/sim/src/ziggurat_tables.hpp)
  set_tests_properties(ziggurat_tables_freshness PROPERTIES LABELS "freshness")
endif()
# The implicit integrator (issue #21): the stiff quarter car of tests/networks, compiled at run time.
target_link_libraries(sim_test_cvode PRIVATE isd_loader)
target_compile_definitions(sim_test_cvode PRIVATE ISD_TEST_NETWORKS_DIR="${PROJECT_SOURCE_DIR}/tests/networks")
# The H-infinity norm (issue #31): the tuned mass damper of tests/networks, compiled at run time.
target_link_libraries(sim_test_hinf PRIVATE isd_loader)
target_compile_definitions(sim_test_hinf PRIVATE ISD_TEST_NETWORKS_DIR="${PROJECT_SOURCE_DIR}/tests/networks")
# Signal inputs (issue #30): networks written by the test, compiled at run time.
target_link_libraries(sim_test_signals PRIVATE isd_loader)

# The several-input gradient (issue #32) against differences, on the same test networks.
target_link_libraries(sim_test_inputs_gradient PRIVATE isd_loader)
target_compile_definitions(sim_test_inputs_gradient PRIVATE ISD_TEST_NETWORKS_DIR="${PROJECT_SOURCE_DIR}/tests/networks")

# Weighted outputs (#31): networks compiled at run time.
target_link_libraries(sim_test_weights PRIVATE isd_loader)
