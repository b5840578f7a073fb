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
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND SCANPLAN_FUZZ_TARGETS ${name})
endforeach()
add_custom_target(fuzzers DEPENDS ${SCANPLAN_FUZZ_TARGETS})
