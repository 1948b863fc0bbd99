# Run by ctest: see CMakeLists.txt beside this file. Fails (FATAL_ERROR) at the first step that does.
file(REMOVE_RECURSE "${WORK}")
set(prefix "${WORK}/prefix")
function(step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(step_out "${out}" PARENT_SCOPE)
endfunction()

step("cmake --install" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
foreach(f bin/isd lib/cmake/isd/isdConfig.cmake lib/cmake/isd/isdConfigVersion.cmake
          include/isd/model.h include/isd/sim/analysis.h include/isd/synth/network.h
          include/isd/codegen/loader.h include/isd/realise/synthesis.h share/isd/networks/series_isd.isd)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
step("isd --version" "${prefix}/bin/isd" --version)
if(NOT step_out MATCHES "${VERSION}")
  message(FATAL_ERROR "installed isd --version printed '${step_out}', expected ${VERSION}")
endif()
# The installed program finds the installed networks by name.
step("installed isd rms series_isd" ${CMAKE_COMMAND} -E env --unset=ISD_NETWORKS_DIR
  "${prefix}/bin/isd" rms series_isd --json)

step("configure the consumer" ${CMAKE_COMMAND} -S "${CONSUMER}" -B "${WORK}/build"
  "-DCMAKE_PREFIX_PATH=${prefix}" "-DCMAKE_BUILD_TYPE=${CONSUMER_BUILD_TYPE}" -DISD_EXPECTED_VERSION=${VERSION}
  "-DCMAKE_CXX_FLAGS=${CONSUMER_CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${CONSUMER_LINK_FLAGS}")
step("build the consumer" ${CMAKE_COMMAND} --build "${WORK}/build" -j 2)
step("run the consumer" ${CMAKE_COMMAND} -E env "ISD_CACHE_DIR=${WORK}/cache" "${WORK}/build/consumer")
message(STATUS "${step_out}")

# The Python module (when built): importable from the installed folder, finding installed networks.
if(PYTHON)
  step("import the installed isd module" ${CMAKE_COMMAND} -E env "PYTHONPATH=${prefix}/${PYTHON_DIR}"
    "ISD_CACHE_DIR=${WORK}/cache" --unset=ISD_NETWORKS_DIR
    ${PYTHON} -c "import isd\nprint(isd.__file__)\nprint(isd.load('series_isd').rms()['rms']['BA'])")
  # (newlines, not semicolons, between the statements: a ';' would split the CMake argument)
  if(NOT step_out MATCHES "^${prefix}/${PYTHON_DIR}/isd")
    message(FATAL_ERROR "import isd did not load the installed module: ${step_out}")
  endif()
endif()
file(REMOVE_RECURSE "${WORK}")
