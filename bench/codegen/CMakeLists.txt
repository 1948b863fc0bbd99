# Generated vs hand-written vs GiNaC-interpreted series ISD: one rhs call, a 100 000-step RK4
# trajectory, and RK4 over 64 parameter sets with rhs_batch. Not a test; see docs/codegen.md.
add_executable(bench_codegen bench_codegen.cpp)
target_link_libraries(bench_codegen PRIVATE isd_loader isd_generated isd_reference isd_warnings isd_fast isd_native
  benchmark::benchmark)
