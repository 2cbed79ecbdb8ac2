find_package(GTest REQUIRED)
include(GoogleTest)

# juggler_add_gtest(NAME SOURCES... LIBS libs...) — one GoogleTest executable, tests discovered.
function(juggler_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/support)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main GTest::gmock juggler_warnings)
  target_compile_definitions(${name} PRIVATE JUGGLER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endfunction()

# juggler_label_gtest(TARGET LABEL...) — adds the LABELs (beside `unit`) to every test discovered
# from a GoogleTest executable (once per target: a second call replaces the first). gtest_discover_tests
# flattens a list passed in PROPERTIES, so the labels are set by an include file that runs after its
# discovered list (`<target>_TESTS`). Labels beyond `driver`: `qemu_unsupported` and `qemu_slow`,
# left out of the aarch64 cross build's run under qemu-aarch64 (README, "Builds").
function(juggler_label_gtest target)
  list(JOIN ARGN ";" labels)
  set(file ${CMAKE_CURRENT_BINARY_DIR}/${target}_labels.cmake)
  file(WRITE ${file} "foreach(t IN LISTS ${target}_TESTS)\n"
                     "  set_tests_properties(\"\${t}\" PROPERTIES LABELS \"unit;${labels}\")\n"
                     "endforeach()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${file})
endfunction()

add_subdirectory(unit)
# The code's format (.clang-format, Debian's clang-format 14).
find_program(JUGGLER_CLANG_FORMAT NAMES clang-format-14 clang-format REQUIRED)
add_test(NAME Format.ClangFormat
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/format_check.sh ${JUGGLER_CLANG_FORMAT} ${PROJECT_SOURCE_DIR})
set_tests_properties(Format.ClangFormat PROPERTIES LABELS unit)
if(JUGGLER_BUILD_PROGRAMS)  # process-level tests need the programs
  add_subdirectory(integration)
  add_subdirectory(fuzz)
  add_subdirectory(hil)
  add_subdirectory(vm)
  add_subdirectory(package)
endif()
