# libFuzzer harnesses, one per reader of outside input (scripts/fuzz.sh runs
# them). Built only with SCANPLAN_FUZZ (clang, ASan+UBSan): every object of the
# project is then instrumented, so the fuzzer sees coverage inside our readers.
add_library(scanplan_fuzz_input STATIC fuzz_input.cc)
target_link_libraries(scanplan_fuzz_input PUBLIC spdlog::spdlog)
scanplan_apply_flags(scanplan_fuzz_input)

file(GLOB fuzz_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cc")
list(REMOVE_ITEM fuzz_sources "${CMAKE_CURRENT_SOURCE_DIR}/fuzz_input.cc")
set(SCANPLAN_FUZZ_TARGETS)
foreach(source IN LISTS fuzz_sources)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE scanplan_fuzz_input ${SCANPLAN_ALL_MODULES})
  if(name STREQUAL "fuzz_cli_values")  # the CLI's parsers live with the CLI
    target_sources(${name} PRIVATE "${PROJECT_SOURCE_DIR}/apps/scanplan/cli_parse.cc")
    target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/apps/scanplan")
    target_link_libraries(${name} PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json)
  endif()
  scanplan_apply_flags(${name})
  target_compile_options(${name} PRIVATE ${SCANPLAN_TEST_CXX_FLAGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND SCANPLAN_FUZZ_TARGETS ${name})
endforeach()
add_custom_target(fuzzers DEPENDS ${SCANPLAN_FUZZ_TARGETS})

# Every input that once failed a harness (fuzz/regressions/TARGET/) is run
# again by it in the sanitizer tests: the fix must hold.
foreach(name IN LISTS SCANPLAN_FUZZ_TARGETS)
  string(REGEX REPLACE "^fuzz_" "" target ${name})
  set(regressions "${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target}")
  if(EXISTS "${regressions}")
    add_test(NAME ${name}_regressions COMMAND ${name} -runs=0 "${regressions}")
    set_tests_properties(${name}_regressions PROPERTIES TIMEOUT 300 LABELS fuzz)
  endif()
endforeach()
