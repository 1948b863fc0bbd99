# Tests of realisation: the positive-real test, the closed-form methods, the series–parallel
# structures and their search, and the one entry point synthesize() (all seeded, all "unit").
file(GLOB ISD_REALISE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS ISD_REALISE_TESTS)
  get_filename_component(name ${src} NAME_WE)
  add_executable(realise_${name} ${src})
  target_link_libraries(realise_${name} PRIVATE isd_realise isd_synth isd_warnings GTest::gtest_main)
  target_compile_definitions(realise_${name} PRIVATE ISD_NETWORKS_DIR="${ISD_NETWORKS_DIR}"
    ISD_PARTS_DIR="${ISD_PARTS_DIR}" ISD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(realise_${name} TEST_PREFIX "realise." PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)
endforeach()
