# End-to-end tests of the `isd` command line against the contract (exit statuses, streams, JSON keys).
add_executable(cli_test_contract test_contract.cpp)
target_link_libraries(cli_test_contract PRIVATE nlohmann_json::nlohmann_json PkgConfig::GINAC GTest::gtest_main isd_warnings)
target_compile_definitions(cli_test_contract PRIVATE ISD_BINARY="$<TARGET_FILE:isd>")
add_dependencies(cli_test_contract isd)
gtest_discover_tests(cli_test_contract PROPERTIES LABELS "integration" DISCOVERY_TIMEOUT 60)

add_executable(cli_test_input_validation test_input_validation.cpp)
target_link_libraries(cli_test_input_validation PRIVATE GTest::gtest_main isd_warnings)
target_compile_definitions(cli_test_input_validation PRIVATE ISD_BINARY="$<TARGET_FILE:isd>")
add_dependencies(cli_test_input_validation isd)
gtest_discover_tests(cli_test_input_validation PROPERTIES LABELS "integration" DISCOVERY_TIMEOUT 60)
