# One GoogleTest program per test_*.cpp file in this folder.
file(GLOB ISD_SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS ISD_SIM_TESTS)
  get_filename_component(name ${src} NAME_WE)
  add_executable(sim_${name} ${src})
  target_link_libraries(sim_${name} PRIVATE isd_sim isd_reference isd_generated isd_warnings GTest::gtest_main Eigen3::Eigen)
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

# The implicit integrator (issue #21): the stiff quarter car of tests/networks, compiled at run time.
target_link_libraries(sim_test_cvode PRIVATE isd_loader)
target_compile_definitions(sim_test_cvode PRIVATE ISD_TEST_NETWORKS_DIR="${PROJECT_SOURCE_DIR}/tests/networks")
