# isd_generated: the checked-in output of isd-codegen for the shipped networks, plus a hand-written
# registry. Plain C++ over isd_core: never GiNaC. Always -Wall -Wextra -Werror: the emitter's output
# must be warning-free. Refresh with `cmake --build BUILD --target regenerate`; the `freshness` test
# fails when the checked-in copy differs from what the current generator writes.
set(ISD_GENERATED_MODELS passive parallel_isd series_isd)
set(ISD_GENERATED_SOURCES src/registry.cpp)
set(ISD_GENERATED_BOOTSTRAP OFF)
foreach(m IN LISTS ISD_GENERATED_MODELS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${m}.cpp)
    list(APPEND ISD_GENERATED_SOURCES ${m}.cpp)
  else()
    set(ISD_GENERATED_BOOTSTRAP ON)
  endif()
endforeach()
if(ISD_GENERATED_BOOTSTRAP)
  # Bootstrapping (the copy was deleted to be rewritten from scratch): an empty registry, so that
  # isd-codegen and the loader still build; run the `regenerate` target, then re-configure.
  message(WARNING "generated/: checked-in models missing; building an empty registry (run the regenerate target)")
  set(ISD_GENERATED_SOURCES src/registry.cpp)
endif()
add_library(isd_generated STATIC ${ISD_GENERATED_SOURCES})
if(ISD_GENERATED_BOOTSTRAP)
  target_compile_definitions(isd_generated PRIVATE ISD_GENERATED_BOOTSTRAP)
endif()
add_library(isd::generated ALIAS isd_generated)
target_include_directories(isd_generated PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(isd_generated PUBLIC isd_core PRIVATE isd_fast isd_native)
target_compile_options(isd_generated PRIVATE -Wall -Wextra -Werror)

# Rewrite the checked-in copy from networks/ with the current generator.
set(ISD_REGENERATE_COMMANDS)
foreach(m IN LISTS ISD_GENERATED_MODELS)
  list(APPEND ISD_REGENERATE_COMMANDS COMMAND isd-codegen ${ISD_NETWORKS_DIR}/${m}.isd -o ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
add_custom_target(regenerate ${ISD_REGENERATE_COMMANDS}
  COMMENT "Regenerating generated/ from networks/ with isd-codegen" VERBATIM)

install(TARGETS isd_generated EXPORT isdTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
