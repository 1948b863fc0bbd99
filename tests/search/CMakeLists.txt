# Tests of the structure search for a slot: the candidates' numeric linear models, the search and the
# admittance classes (all seeded). The candidates themselves are realise/'s (tests/realise).
file(GLOB ISD_SEARCH_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS ISD_SEARCH_TESTS)
  get_filename_component(name ${src} NAME_WE)
  add_executable(search_${name} ${src})
  target_link_libraries(search_${name} PRIVATE isd_search isd_synth isd_warnings GTest::gtest_main)
  target_compile_definitions(search_${name} PRIVATE ISD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(search_${name} TEST_PREFIX "search." PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)
endforeach()
