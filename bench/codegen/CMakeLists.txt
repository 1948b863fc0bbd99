# Generated vs hand-written vs GiNaC-interpreted series ISD: one rhs call, a 100 000-step RK4
# trajectory, and RK4 over 64 parameter sets with rhs_batch. Not a test; see docs/codegen.md.
add_executable(bench_codegen bench_codegen.cpp)
target_link_libraries(bench_codegen PRIVATE isd_loader isd_generated isd_reference isd_warnings isd_fast isd_native
  benchmark::benchmark)
# The same generated series ISD compiled for the x86-64 baseline (SSE2, no -march=native), linked
# beside the native one under another entry name: what a generic build runs, so that a regression
# there shows in the same report (rows "..._x86_64").
add_library(bench_series_isd_x86_64 OBJECT ${PROJECT_SOURCE_DIR}/generated/series_isd.cpp)
target_include_directories(bench_series_isd_x86_64 PRIVATE ${PROJECT_SOURCE_DIR}/generated)
target_compile_definitions(bench_series_isd_x86_64 PRIVATE isd_model_series_isd=isd_model_series_isd_x86_64)
target_link_libraries(bench_series_isd_x86_64 PRIVATE isd_core isd_fast)
target_compile_options(bench_series_isd_x86_64 PRIVATE -march=x86-64 -mtune=generic)
# A deliberate second compilation (another ISA, another symbol): the one-home rule of
# tests/architecture lets a target that says so through.
set_target_properties(bench_series_isd_x86_64 PROPERTIES ISD_SECOND_COMPILATION "the x86-64 baseline of a benchmark")
target_link_libraries(bench_codegen PRIVATE bench_series_isd_x86_64)

# The linearisation interpreted (no compiler) against the compiled table: prepare + linear,
# linear_p and a covariance RMS, series ISD and a 9-state half car (docs/codegen.md).
add_executable(bench_interpreted bench_interpreted.cpp)
target_link_libraries(bench_interpreted PRIVATE isd_loader isd_generated isd_sim isd_warnings isd_fast isd_native
  benchmark::benchmark)
