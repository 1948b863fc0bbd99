# isd_optim: the paper's GA (pagmo2 sga), NSGA-II, Ceres refinement and the calibration of what the
# paper leaves unstated. Knows models only through isd_sim / the isd_model table.
file(GLOB ISD_OPTIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(ISD_OPTIM_SOURCES)
  add_library(isd_optim STATIC ${ISD_OPTIM_SOURCES})
else()
  add_library(isd_optim INTERFACE)
endif()
add_library(isd::optim ALIAS isd_optim)
if(ISD_OPTIM_SOURCES)
  target_include_directories(isd_optim PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(isd_optim PUBLIC isd_sim PRIVATE isd_support Pagmo::pagmo Ceres::ceres isd_warnings Threads::Threads)
else()
  target_include_directories(isd_optim INTERFACE
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(isd_optim INTERFACE isd_sim)
endif()
