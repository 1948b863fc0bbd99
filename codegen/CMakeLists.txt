# codegen: the emitter (DerivedModel → plain C++), the isd-codegen tool, and the run-time loader
# (compile a user's network into a shared object, cache it, dlopen it). See docs/codegen.md.

# The emitter needs only the DerivedModel struct (a header) and GiNaC, not synth's parser: it is
# built and unit-tested on hand-made DerivedModels independently of derive().
add_library(isd_codegen STATIC src/expr.cpp src/emit.cpp src/hash.cpp src/hoist.cpp src/road_kernels.cpp
  src/linear_p.cpp src/user_text.cpp)
add_library(isd::codegen ALIAS isd_codegen)
target_include_directories(isd_codegen PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/synth/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(isd_codegen PUBLIC isd_core PkgConfig::GINAC PRIVATE isd_warnings)

# parse → derive → emit in one call (isd/codegen/emit_network.h), for everything that starts from a
# network file: the CLI, the isd-codegen tool, the loader, the tests. Apart from isd_codegen, which
# stays free of synth's parser.
add_library(isd_codegen_network STATIC src/emit_network.cpp)
add_library(isd::codegen_network ALIAS isd_codegen_network)
target_link_libraries(isd_codegen_network PUBLIC isd_codegen isd_synth PRIVATE isd_warnings)

# model.h is embedded in the loader so that a run-time compile needs no source tree.
set(ISD_MODEL_H "${PROJECT_SOURCE_DIR}/core/include/isd/model.h")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${ISD_MODEL_H}")
file(READ "${ISD_MODEL_H}" ISD_MODEL_H_TEXT)
configure_file(src/model_h_text.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/model_h_text.cpp" @ONLY)

add_library(isd_loader STATIC src/loader.cpp src/process.cpp "${CMAKE_CURRENT_BINARY_DIR}/model_h_text.cpp")
add_library(isd::loader ALIAS isd_loader)
target_include_directories(isd_loader PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(isd_loader PUBLIC isd_codegen isd_codegen_network isd_synth PRIVATE isd_generated isd_warnings ${CMAKE_DL_LIBS}
  Threads::Threads)
target_compile_definitions(isd_loader PRIVATE
  ISD_SOURCE_NETWORKS_DIR="${ISD_NETWORKS_DIR}"
  ISD_INSTALL_NETWORKS_DIR="${CMAKE_INSTALL_FULL_DATADIR}/isd/networks")

add_executable(isd-codegen tools/isd_codegen_main.cpp)
target_link_libraries(isd-codegen PRIVATE isd_codegen_network isd_warnings)

install(TARGETS isd_codegen isd_codegen_network isd_loader EXPORT isdTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS isd-codegen RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
