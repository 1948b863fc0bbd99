# isd_report: `isd reproduce` — the whole seed paper (tables, figures via gnuplot, report.html).
# Uses every step above it (docs/architecture.md); gnuplot is needed only at run time.
file(GLOB ISD_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(isd_report STATIC ${ISD_REPORT_SOURCES})
add_library(isd::report ALIAS isd_report)
set_target_properties(isd_report PROPERTIES EXPORT_NAME report)
target_include_directories(isd_report PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# codegen's loader turns networks/*.isd into compiled models; the reference models are the fallback.
set(ISD_REPORT_DEPS isd_optim isd_reference isd_loader isd_support)
target_link_libraries(isd_report PUBLIC isd_sim PRIVATE ${ISD_REPORT_DEPS} nlohmann_json::nlohmann_json Ceres::ceres Eigen3::Eigen
  Threads::Threads isd_warnings)
target_compile_definitions(isd_report PRIVATE ISD_VERSION_STRING="${PROJECT_VERSION}"
  ISD_NETWORKS_DIR="${ISD_NETWORKS_DIR}")

install(TARGETS isd_report EXPORT isdTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
