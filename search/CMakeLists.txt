# isd_search: structure search for a slot of a network — the series–parallel candidates of realise/
# (one per admittance family), their numeric linear models (no compile per candidate), the search
# itself and the optimisation over an admittance class (docs/search.md).
file(GLOB ISD_SEARCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(isd_search STATIC ${ISD_SEARCH_SOURCES})
add_library(isd::search ALIAS isd_search)
set_target_properties(isd_search PROPERTIES EXPORT_NAME search)
target_include_directories(isd_search PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# isd_realise last: Debian's Ceres is a static library whose Eigen instances (inline functions, kept
# once per program) are compiled without the sanitizers, where Eigen assumes malloc is aligned; under
# ASan it does not (handmade alignment). A program must therefore meet isd_sim's Eigen before
# libceres.a's, or a vector allocated by Ceres's copy is freed by ours (a heap-buffer-overflow found
# by the asan-ubsan preset when realise's Ceres came first).
target_link_libraries(isd_search PUBLIC PkgConfig::GINAC isd_synth isd_optim isd_sim isd_core isd_realise
  PRIVATE isd_warnings)

install(TARGETS isd_search EXPORT isdTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
