# Benchmarks of the analyses (docs/analysis.md records the medians). Not part of the test run.
add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE isd_sim isd_reference isd_loader benchmark::benchmark isd_warnings)
# The stiff network of the integrator benchmark (issue #21) is compiled at run time.
target_compile_definitions(bench_sim PRIVATE ISD_TEST_NETWORKS_DIR="${PROJECT_SOURCE_DIR}/tests/networks")
if(TARGET isd_generated)
  # The checked-in generated models, benchmarked side by side when the registry has them.
  target_link_libraries(bench_sim PRIVATE isd_generated)
  target_compile_definitions(bench_sim PRIVATE ISD_BENCH_HAVE_GENERATED)
endif()
