# Unit tests of isd_support: output files and directories, bounded input, the stop flag, progress.
add_executable(support_test_files test_files.cpp)
target_link_libraries(support_test_files PRIVATE isd_support GTest::gtest_main isd_warnings)
gtest_discover_tests(support_test_files PROPERTIES LABELS "unit")

add_executable(support_test_progress test_progress.cpp)
target_link_libraries(support_test_progress PRIVATE isd_support GTest::gtest_main isd_warnings)
gtest_discover_tests(support_test_progress PROPERTIES LABELS "unit")
