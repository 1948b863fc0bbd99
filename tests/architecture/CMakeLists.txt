# The dependency rules of docs/architecture.md, checked against the build (label `architecture`).
# CMake writes what it knows of every target of the flow (sources, include folder, direct link
# libraries) to targets.json; check_architecture.py reads each source's #includes and fails on any
# include or link that crosses the table, and on a source file that two targets compile (every
# target of the build is listed for that; tests/, bench/ and fuzz/ may use everything but must not
# compile a library's source a second time either). The checker's own tests feed it a forbidden
# include, a forbidden link and a source compiled twice, and expect it to name them.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(ISD_ARCH_DIRS support core synth realise draw codegen generated reference sim optim search distrib report app cli python)
# Written when the whole tree is configured (deferred to the end of the top-level CMakeLists.txt),
# so that the folders configured after this one (bench/, fuzz/) are in it too.
function(isd_write_architecture_targets out table_dirs)
  set(json "[")
  set(sep "")
  set(dirs "${PROJECT_SOURCE_DIR}")
  while(dirs)
    list(POP_FRONT dirs d)
    get_property(sub DIRECTORY "${d}" PROPERTY SUBDIRECTORIES)
    list(APPEND dirs ${sub})
    file(RELATIVE_PATH dir "${PROJECT_SOURCE_DIR}" "${d}")
    # Targets of the table's folders are checked against their rows; all others ("table": false:
    # tests/, bench/, fuzz/, …) only for the one-home rule.
    set(in_table false)
    if(dir STREQUAL "")
      set(dir core)
      set(dir_targets isd_core)  # defined in the top-level CMakeLists.txt
      set(in_table true)
    else()
      get_property(dir_targets DIRECTORY "${d}" PROPERTY BUILDSYSTEM_TARGETS)
      if(dir IN_LIST table_dirs)
        set(in_table true)
      endif()
    endif()
    foreach(t IN LISTS dir_targets)
      get_target_property(type ${t} TYPE)
      if(type STREQUAL "UTILITY")
        continue()
      endif()
      get_target_property(src_dir ${t} SOURCE_DIR)
      # A target that compiles another's source on purpose says why (ISD_SECOND_COMPILATION).
      get_target_property(second ${t} ISD_SECOND_COMPILATION)
      if(second)
        set(second true)
      else()
        set(second false)
      endif()
      set(sources "")
      set(ssep "")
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
      set(linkjson "")
      set(lsep "")
      if(links)
        foreach(l IN LISTS links)
          string(REPLACE "\"" "\\\"" l "${l}")
          string(APPEND linkjson "${lsep}\"${l}\"")
          set(lsep ",")
        endforeach()
      endif()
      if(dir STREQUAL "core")
        set(src_dir "${PROJECT_SOURCE_DIR}/core")
      endif()
      string(APPEND json "${sep}\n {\"name\": \"${t}\", \"type\": \"${type}\", \"sources\": [${sources}], "
                         "\"include_dirs\": [\"${src_dir}/include\"], \"links\": [${linkjson}], \"table\": ${in_table}, \"second_compilation\": ${second}}")
      set(sep ",")
    endforeach()
  endwhile()
  string(APPEND json "\n]\n")
  file(WRITE "${out}" "${json}")
endfunction()
# (EVAL: the arguments are taken now, not when the call runs in the top-level folder.)
cmake_language(EVAL CODE "cmake_language(DEFER DIRECTORY [[${PROJECT_SOURCE_DIR}]] CALL isd_write_architecture_targets
  [[${CMAKE_CURRENT_BINARY_DIR}/targets.json]] [[${ISD_ARCH_DIRS}]])")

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
add_test(NAME architecture_checker_sees_a_source_compiled_twice COMMAND ${ISD_ARCH_CHECK}
  --extra-source isd_app=${PROJECT_SOURCE_DIR}/cli/src/main.cpp)
set_tests_properties(architecture_checker_sees_a_source_compiled_twice PROPERTIES LABELS "architecture"
  PASS_REGULAR_EXPRESSION "cli/src/main.cpp is compiled into 2 targets \\(isd, isd_app\\)[^\n]*\n[^\n]*1 violation")
set_tests_properties(architecture_checker_sees_sim_including_synth PROPERTIES LABELS "architecture"
  PASS_REGULAR_EXPRESSION "isd_sim: tests/architecture/fixtures/includes_synth.cpp includes <isd/synth/network.h> \\(isd_synth\\), not allowed[^\n]*\n[^\n]*1 violation")
set_tests_properties(architecture_checker_sees_generated_including_ginac PROPERTIES LABELS "architecture"
  PASS_REGULAR_EXPRESSION "isd_generated: tests/architecture/fixtures/includes_ginac.cpp includes <ginac/ginac.h> \\(GiNaC\\), not allowed[^\n]*\n[^\n]*1 violation")
set_tests_properties(architecture_checker_sees_sim_linking_synth PROPERTIES LABELS "architecture"
  PASS_REGULAR_EXPRESSION "isd_sim: links `isd_synth` \\(isd_synth\\), not allowed[^\n]*\n[^\n]*1 violation")
