# End-to-end tests of the `isd` command line against the contract (exit statuses, streams, JSON keys).
add_executable(cli_test_contract test_contract.cpp)
target_link_libraries(cli_test_contract PRIVATE nlohmann_json::nlohmann_json PkgConfig::GINAC GTest::gtest_main isd_warnings)
target_compile_definitions(cli_test_contract PRIVATE ISD_BINARY="$<TARGET_FILE:isd>")
add_dependencies(cli_test_contract isd)
gtest_discover_tests(cli_test_contract PROPERTIES LABELS "integration" DISCOVERY_TIMEOUT 60)

add_executable(cli_test_codegen_standalone test_codegen_standalone.cpp)
target_link_libraries(cli_test_codegen_standalone PRIVATE GTest::gtest_main isd_warnings)
target_compile_definitions(cli_test_codegen_standalone PRIVATE ISD_BINARY="$<TARGET_FILE:isd>")
add_dependencies(cli_test_codegen_standalone isd)
gtest_discover_tests(cli_test_codegen_standalone PROPERTIES LABELS "integration" DISCOVERY_TIMEOUT 60)

add_executable(cli_test_numeric_trust test_numeric_trust.cpp)
target_link_libraries(cli_test_numeric_trust PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main isd_warnings)
target_compile_definitions(cli_test_numeric_trust PRIVATE ISD_BINARY="$<TARGET_FILE:isd>"
                                                          ISD_NETWORKS_DIR="${PROJECT_SOURCE_DIR}/networks")
add_dependencies(cli_test_numeric_trust isd)
gtest_discover_tests(cli_test_numeric_trust PROPERTIES LABELS "integration" DISCOVERY_TIMEOUT 60)
