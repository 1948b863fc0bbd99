# The dependency rules of docs/architecture.md, checked against the build (label `architecture`).
# CMake writes what it knows of every target of the flow (sources, include folder, direct link
# libraries) to targets.json; check_architecture.py reads each source's #includes and fails on any
# include or link that crosses the table. The checker's own tests feed it a forbidden include and
# a forbidden link and expect it to name them.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(ISD_ARCH_DIRS support core synth realise draw codegen generated reference sim optim search distrib report cli python)
set(json "[")
set(sep "")
foreach(dir IN LISTS ISD_ARCH_DIRS)
  if(NOT EXISTS "${PROJECT_SOURCE_DIR}/${dir}/CMakeLists.txt" AND NOT dir STREQUAL "core")
    continue()
  endif()
  if(dir STREQUAL "core")
    set(dir_targets isd_core)  # defined in the top-level CMakeLists.txt
  else()
    get_property(dir_targets DIRECTORY "${PROJECT_SOURCE_DIR}/${dir}" PROPERTY BUILDSYSTEM_TARGETS)
  endif()
  foreach(t IN LISTS dir_targets)
    get_target_property(type ${t} TYPE)
    if(type STREQUAL "UTILITY")
      continue()
    endif()
    get_target_property(src_dir ${t} SOURCE_DIR)
    set(sources "")
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(srcs ${t} SOURCES)
      foreach(s IN LISTS srcs)
        if(NOT IS_ABSOLUTE "${s}")
          set(s "${src_dir}/${s}")
        endif()
        string(APPEND sources "${ssep}\"${s}\"")
        set(ssep ",")
      endforeach()
      get_target_property(links ${t} LINK_LIBRARIES)
    else()
      get_target_property(links ${t} INTERFACE_LINK_LIBRARIES)
    endif()
    set(ssep "")
    set(linkjson "")
    if(links)
      foreach(l IN LISTS links)
        string(REPLACE "\"" "\\\"" l "${l}")
        string(APPEND linkjson "${lsep}\"${l}\"")
        set(lsep ",")
      endforeach()
    endif()
    set(lsep "")
    if(dir STREQUAL "core")
      set(src_dir "${PROJECT_SOURCE_DIR}/core")
    endif()
    string(APPEND json "${sep}\n {\"name\": \"${t}\", \"type\": \"${type}\", \"sources\": [${sources}], "
                       "\"include_dirs\": [\"${src_dir}/include\"], \"links\": [${linkjson}]}")
    set(sep ",")
  endforeach()
endforeach()
string(APPEND json "\n]\n")
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/targets.json" "${json}")

set(ISD_ARCH_CHECK ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_architecture.py
  --table ${PROJECT_SOURCE_DIR}/docs/architecture.md --targets ${CMAKE_CURRENT_BINARY_DIR}/targets.json
  --source-root ${PROJECT_SOURCE_DIR})
add_test(NAME architecture_rules COMMAND ${ISD_ARCH_CHECK})
set_tests_properties(architecture_rules PROPERTIES LABELS "architecture")

# The checker's own tests: each must find exactly the one planted violation.
add_test(NAME architecture_checker_sees_sim_including_synth COMMAND ${ISD_ARCH_CHECK}
  --extra-source isd_sim=${CMAKE_CURRENT_SOURCE_DIR}/fixtures/includes_synth.cpp)
add_test(NAME architecture_checker_sees_generated_including_ginac COMMAND ${ISD_ARCH_CHECK}
  --extra-source isd_generated=${CMAKE_CURRENT_SOURCE_DIR}/fixtures/includes_ginac.cpp)
add_test(NAME architecture_checker_sees_sim_linking_synth COMMAND ${ISD_ARCH_CHECK}
  --extra-link isd_sim=isd_synth)
set_tests_properties(architecture_checker_sees_sim_including_synth PROPERTIES LABELS "architecture"
  PASS_REGULAR_EXPRESSION "isd_sim: tests/architecture/fixtures/includes_synth.cpp includes <isd/synth/network.h> \\(isd_synth\\), not allowed[^\n]*\n[^\n]*1 violation")
set_tests_properties(architecture_checker_sees_generated_including_ginac PROPERTIES LABELS "architecture"
  PASS_REGULAR_EXPRESSION "isd_generated: tests/architecture/fixtures/includes_ginac.cpp includes <ginac/ginac.h> \\(GiNaC\\), not allowed[^\n]*\n[^\n]*1 violation")
set_tests_properties(architecture_checker_sees_sim_linking_synth PROPERTIES LABELS "architecture"
  PASS_REGULAR_EXPRESSION "isd_sim: links `isd_synth` \\(isd_synth\\), not allowed[^\n]*\n[^\n]*1 violation")
