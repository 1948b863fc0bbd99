# The Python module `isd` (pybind11; NumPy arrays at run time). Built only when pybind11 and a
# Python 3 with its development files and NumPy are found; otherwise skipped with a message.
#
# Debian's pybind11-dev and python3-numpy belong to /usr/bin/python3: prefer it over another
# python3 earlier on PATH (pyenv) unless the user names one with -DPython3_EXECUTABLE=….
if(NOT ISD_BUILD_PYTHON)
  message(STATUS "isd Python module: skipped (ISD_BUILD_PYTHON is OFF)")
  return()
endif()
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python 3 interpreter (the isd module is built for it)")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 CONFIG QUIET)
if(NOT (Python3_FOUND AND Python3_NumPy_FOUND AND pybind11_FOUND))
  message(STATUS "isd Python module: skipped (needs pybind11, Python 3 development files and NumPy)")
  return()
endif()

# The module links the application library (app/, isd_app) that the `isd` program links: loading
# with set/fill, the physical sanity checks, the road options and every subcommand's result are one
# code, compiled once, for `isd` and `import isd`, so numbers and messages cannot drift apart
# (docs/python.md, "How it is built"). The bindings are hidden, as pybind11 wants.
pybind11_add_module(isd_python MODULE NO_EXTRAS src/module.cpp src/network.cpp src/bridge.cpp)
set_target_properties(isd_python PROPERTIES OUTPUT_NAME isd LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(isd_python PRIVATE isd_app isd_sim isd_synth isd_support isd_core CLI11::CLI11
  nlohmann_json::nlohmann_json isd_warnings)

# Where `import isd` finds the installed module: ISD_PYTHON_INSTALL_DIR (relative to the install
# prefix). By default the first of the interpreter's site-packages folders (site.getsitepackages())
# that lies under the prefix — /usr/local/lib/python3.X/dist-packages on Debian with the default
# prefix, which /usr/bin/python3 searches — else lib/python3.X/site-packages (then set PYTHONPATH).
if(NOT DEFINED ISD_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c
    "import site, sys, os; p = os.path.join(sys.argv[1], ''); print(next((d[len(p):] for d in site.getsitepackages() if d.startswith(p)), ''))"
    "${CMAKE_INSTALL_PREFIX}" OUTPUT_VARIABLE _isd_py_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT _isd_py_dir)
    set(_isd_py_dir "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages")
  endif()
  set(ISD_PYTHON_INSTALL_DIR "${_isd_py_dir}" CACHE STRING "Install folder of the isd Python module, relative to the prefix")
endif()
install(TARGETS isd_python LIBRARY DESTINATION ${ISD_PYTHON_INSTALL_DIR})
set(ISD_PYTHON_BUILD_DIR ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)
set(ISD_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)
