# One GoogleTest program per test_*.cpp file in this folder; all seeded, all on the covariance
# method except one short simulation check of the batched, common-random-numbers route.
file(GLOB ISD_OPTIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS ISD_OPTIM_TESTS)
  get_filename_component(name ${src} NAME_WE)
  add_executable(optim_${name} ${src})
  # Ceres: test_refine_exact compares the analytic cost function with Ceres's numeric one.
  target_link_libraries(optim_${name} PRIVATE isd_optim isd_reference isd_generated Ceres::ceres isd_warnings
                        GTest::gtest_main)
  gtest_discover_tests(optim_${name} TEST_PREFIX "optim." PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)
endforeach()
