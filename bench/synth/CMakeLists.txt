# Google Benchmark programs of the symbolic derivation (not part of the test run).
add_executable(bench_derive bench_derive.cpp)
target_link_libraries(bench_derive PRIVATE isd_synth isd_core isd_warnings benchmark::benchmark)  # isd_core: isa_context.h
