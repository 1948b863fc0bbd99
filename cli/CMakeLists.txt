# The `isd` command line (CLI11 for arguments, nlohmann_json for --json).
add_executable(isd src/main.cpp src/common.cpp src/cmd_derive.cpp src/cmd_analysis.cpp src/cmd_optimize.cpp src/problem.cpp
  src/cmd_draw.cpp src/cmd_synthesis.cpp src/cmd_linear.cpp src/suggest.cpp src/cmd_cache.cpp src/cmd_enumerate.cpp
  src/cmd_sweep.cpp src/distributed.cpp src/cmd_optimize_class.cpp src/units.cpp src/cmd_report.cpp src/cmd_bench.cpp
  src/examples.cpp src/cmd_hinf.cpp)
target_link_libraries(isd PRIVATE isd_draw isd_search isd_loader isd_generated isd_sim isd_optim isd_report isd_support isd_distrib CLI11::CLI11 nlohmann_json::nlohmann_json
  isd_warnings)
target_compile_definitions(isd PRIVATE ISD_VERSION="${PROJECT_VERSION}")
install(TARGETS isd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
