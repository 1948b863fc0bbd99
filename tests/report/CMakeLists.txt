# tests/report: the quick `isd reproduce` smoke run (label integration) and the headless-browser
# check of report.html (label browser; needs /usr/bin/chromium, skipped with a message otherwise).
add_executable(report_test_reproduce test_reproduce.cpp)
target_link_libraries(report_test_reproduce PRIVATE isd_report nlohmann_json::nlohmann_json isd_warnings GTest::gtest_main)
gtest_discover_tests(report_test_reproduce PROPERTIES LABELS "integration" DISCOVERY_TIMEOUT 60)

add_executable(report_test_browser test_browser.cpp)
target_link_libraries(report_test_browser PRIVATE isd_report isd_warnings GTest::gtest_main)
gtest_discover_tests(report_test_browser PROPERTIES LABELS "browser" DISCOVERY_TIMEOUT 60)

# The steps of a run one by one (report/src/run.h is private to isd_report: included by path).
add_executable(report_test_steps test_steps.cpp)
target_include_directories(report_test_steps PRIVATE ${PROJECT_SOURCE_DIR}/report/src)
target_link_libraries(report_test_steps PRIVATE isd_report isd_optim nlohmann_json::nlohmann_json isd_warnings
  GTest::gtest_main)
gtest_discover_tests(report_test_steps PROPERTIES LABELS "integration" DISCOVERY_TIMEOUT 60)
