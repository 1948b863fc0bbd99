# Hand-written C++ follows .clang-format (label `format`); generated/ keeps the generator's layout.
find_program(ISD_CLANG_FORMAT NAMES clang-format clang-format-14)
if(ISD_CLANG_FORMAT)
  add_test(NAME format_hand_written_code COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${ISD_CLANG_FORMAT}
    -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_format.cmake)
  set_tests_properties(format_hand_written_code PROPERTIES LABELS "format" TIMEOUT 300)
else()
  message(WARNING "clang-format not found: the format test is not built (scripts/install-deps.sh installs it)")
endif()
