# isd_reference: the seed paper's three quarter-car models written by hand in plain C++, filling the
# same isd_model table as generated/ does. They are the independent check on the symbolic pipeline
# and what sim/ benchmarks and tests run on. Uses isd_core only (docs/architecture.md).
add_library(isd_reference STATIC src/reference.cpp)
add_library(isd::reference ALIAS isd_reference)
set_target_properties(isd_reference PROPERTIES EXPORT_NAME reference)
target_include_directories(isd_reference PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(isd_reference PUBLIC isd_core PRIVATE isd_warnings isd_fast isd_native)

install(TARGETS isd_reference EXPORT isdTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
