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

# What `isd` promises about the files it writes and about Ctrl-C (docs/files.md).
add_executable(cli_test_files test_files.cpp)
target_link_libraries(cli_test_files PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main isd_warnings)
target_compile_definitions(cli_test_files PRIVATE ISD_BINARY="$<TARGET_FILE:isd>")
add_dependencies(cli_test_files isd)
gtest_discover_tests(cli_test_files PROPERTIES LABELS "integration" DISCOVERY_TIMEOUT 60)

add_executable(cli_test_input_validation test_input_validation.cpp)
target_link_libraries(cli_test_input_validation PRIVATE GTest::gtest_main isd_warnings)
target_compile_definitions(cli_test_input_validation PRIVATE ISD_BINARY="$<TARGET_FILE:isd>")
add_dependencies(cli_test_input_validation isd)
gtest_discover_tests(cli_test_input_validation PROPERTIES LABELS "integration" DISCOVERY_TIMEOUT 60)

# The white-velocity road (--f0 0, --kappa) and the literature's quarter car (docs/road.md, docs/literature.md).
add_executable(cli_test_h2_road test_h2_road_cli.cpp)
target_link_libraries(cli_test_h2_road PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main isd_warnings)
target_compile_definitions(cli_test_h2_road PRIVATE ISD_BINARY="$<TARGET_FILE:isd>")
add_dependencies(cli_test_h2_road isd)
gtest_discover_tests(cli_test_h2_road PROPERTIES LABELS "integration" DISCOVERY_TIMEOUT 60)

add_executable(cli_test_numeric_trust test_numeric_trust.cpp)
target_link_libraries(cli_test_numeric_trust PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main isd_warnings)
target_compile_definitions(cli_test_numeric_trust PRIVATE ISD_BINARY="$<TARGET_FILE:isd>"
                                                          ISD_NETWORKS_DIR="${PROJECT_SOURCE_DIR}/networks")
add_dependencies(cli_test_numeric_trust isd)
gtest_discover_tests(cli_test_numeric_trust PROPERTIES LABELS "integration" DISCOVERY_TIMEOUT 60)

# Design problems as data (#14): --objective, --constraint, baseline, the seat example, JSON keys.
add_executable(cli_test_problem test_problem.cpp)
target_link_libraries(cli_test_problem PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main isd_warnings)
target_compile_definitions(cli_test_problem PRIVATE ISD_BINARY="$<TARGET_FILE:isd>")
add_dependencies(cli_test_problem isd)
gtest_discover_tests(cli_test_problem PROPERTIES LABELS "integration" DISCOVERY_TIMEOUT 60)
