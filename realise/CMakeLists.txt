# isd_realise: the realisation of an admittance Y(s) = F/v as a one-port (docs/synthesis.md), in one
# place: the positive-real and regularity tests, every method (Foster, Cauer, the series–parallel
# reductions and structure search, Bott–Duffin, Brune), the choice of `auto`, and the one check of a
# realisation against Y. Below it only synth/ (the network model, the expression reader).
file(GLOB ISD_REALISE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(isd_realise STATIC ${ISD_REALISE_SOURCES})
add_library(isd::realise ALIAS isd_realise)
set_target_properties(isd_realise PROPERTIES EXPORT_NAME realise)
target_include_directories(isd_realise PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(isd_realise PUBLIC PkgConfig::GINAC isd_synth PRIVATE Ceres::ceres Eigen3::Eigen isd_warnings)

install(TARGETS isd_realise EXPORT isdTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
