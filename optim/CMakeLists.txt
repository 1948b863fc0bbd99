# isd_optim: the paper's GA (pagmo2 sga), NSGA-II, Ceres refinement and the calibration of what the
# paper leaves unstated. Knows models only through isd_sim / the isd_model table.
file(GLOB ISD_OPTIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(isd_optim STATIC ${ISD_OPTIM_SOURCES})
add_library(isd::optim ALIAS isd_optim)
set_target_properties(isd_optim PROPERTIES EXPORT_NAME optim)
target_include_directories(isd_optim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(isd_optim PUBLIC isd_sim PRIVATE isd_support Pagmo::pagmo Ceres::ceres Eigen3::Eigen isd_warnings
  Threads::Threads)

install(TARGETS isd_optim EXPORT isdTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
