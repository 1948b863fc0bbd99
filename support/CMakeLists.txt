# isd_support: the one place that writes output files and directories (temporary beside the
# target + fsync + rename, never following symlinks, never replacing what isd did not make), reads
# bounded input files, and owns the process-wide stop flag and signal handling. Every layer may use
# it; it uses nothing but the C++ standard library and POSIX.
add_library(isd_support STATIC src/files.cpp src/interrupt.cpp)
add_library(isd::support ALIAS isd_support)
target_include_directories(isd_support PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(isd_support PUBLIC Threads::Threads PRIVATE isd_warnings)
install(TARGETS isd_support EXPORT isdTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
