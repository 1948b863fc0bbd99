# The installed package as a user embedding isd sees it (label `install`): install this build into a
# temporary prefix, configure and build a small consumer project with find_package(isd CONFIG
# REQUIRED), run it (it derives a network from a string, compiles it at run time, and checks its
# covariance RMS against a closed form), and check the installed `isd` program and version file.
add_test(NAME install_find_package_consumer COMMAND ${CMAKE_COMMAND}
  -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work
  -DCONSUMER=${CMAKE_CURRENT_SOURCE_DIR}/consumer -DVERSION=${PROJECT_VERSION}
  # The consumer is compiled with this build's flags, as a user must for static libraries built with
  # them (the sanitizer configuration's libraries need the sanitizer runtime at link time).
  "-DCONSUMER_CXX_FLAGS=${CMAKE_CXX_FLAGS}" "-DCONSUMER_LINK_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
  "-DCONSUMER_BUILD_TYPE=${CMAKE_BUILD_TYPE}"
  # The Python module, when built: `import isd` from the installed site-packages folder.
  "-DPYTHON=$<$<TARGET_EXISTS:isd_python>:${ISD_PYTHON_EXECUTABLE}>" "-DPYTHON_DIR=${ISD_PYTHON_INSTALL_DIR}"
  -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(install_find_package_consumer PROPERTIES LABELS "install" TIMEOUT 900
  RUN_SERIAL TRUE)

# The quick start's reproduce builds only the program (no tests, benchmarks or Python module), and
# its test builds all of them: two scratch configurations, dry-run builds (nothing is compiled).
add_test(NAME install_quickstart_targets
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/quickstart_targets.sh ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/quickstart_targets)
set_tests_properties(install_quickstart_targets PROPERTIES LABELS "install" TIMEOUT 300)
