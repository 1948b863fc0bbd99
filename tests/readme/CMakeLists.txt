# The README as a newcomer runs it (label `integration`): every shell block in order, in an empty
# folder, with the built `isd` first on PATH, and the Python blocks with the built module; a command
# that exits non-zero fails the test with its line in the page (run_blocks.py).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  set(_readme_python_args "")
  if(TARGET isd_python)
    set(_readme_python_args --python-path ${ISD_PYTHON_BUILD_DIR} --python ${ISD_PYTHON_EXECUTABLE})
  endif()
  add_test(NAME readme_commands_run_as_written
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_blocks.py ${PROJECT_SOURCE_DIR}/README.md
            --isd $<TARGET_FILE:isd> ${_readme_python_args} --timeout 1500)
  set_tests_properties(readme_commands_run_as_written PROPERTIES LABELS "integration" TIMEOUT 1800)
endif()
