# The `isd` command line: main() only — the subcommands, their options and their output are the
# application library (app/, isd_app); main() builds the CLI11 app from them, runs the chosen one
# and maps errors to exit statuses.
add_executable(isd src/main.cpp)
target_link_libraries(isd PRIVATE isd_app isd_distrib isd_generated isd_optim isd_synth isd_support CLI11::CLI11
  isd_warnings)
target_compile_definitions(isd PRIVATE ISD_VERSION="${PROJECT_VERSION}")
install(TARGETS isd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
