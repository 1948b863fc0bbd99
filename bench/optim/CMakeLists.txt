# Google Benchmark programs of the optimiser (not part of the test run).
add_executable(bench_optim bench_optim.cpp)
target_link_libraries(bench_optim PRIVATE isd_optim isd_reference isd_generated isd_warnings benchmark::benchmark)
# peak(), vdv(), mean_square() objectives: one evaluation and one GA generation over a bump.
add_executable(bench_time_domain bench_time_domain.cpp)
target_link_libraries(bench_time_domain PRIVATE isd_optim isd_generated isd_warnings benchmark::benchmark)
