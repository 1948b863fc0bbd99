# Benchmarks of the analyses (docs/analysis.md records the medians). Not part of the test run.
add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE isd_sim isd_reference benchmark::benchmark isd_warnings)
if(TARGET isd_generated)
  # The checked-in generated models, benchmarked side by side when the registry has them.
  target_link_libraries(bench_sim PRIVATE isd_generated)
  target_compile_definitions(bench_sim PRIVATE ISD_BENCH_HAVE_GENERATED)
endif()
