# Google Benchmark programs of the simulator step: one executable per *_bench.cpp in this folder.
file(GLOB ISD_SIM_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src IN LISTS ISD_SIM_BENCHES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(sim_${name} ${src})
  target_link_libraries(sim_${name} PRIVATE isd_sim isd_reference isd_warnings benchmark::benchmark_main)
endforeach()
