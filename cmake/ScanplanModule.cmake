# scanplan_module(NAME DEPS <modules...> LIBS <external targets...> [TEST_LIBS ...])
#
# Declares the module src/scanplan/<NAME>/ as the library target scanplan_<NAME>
# (alias scanplan::<NAME>). The folder is the module: every *.cc in it is a
# source, every *_test.cc beside them a GoogleTest test linked into
# scanplan_<NAME>_test. DEPS names the scanplan modules below it (DESIGN.md's
# layer table); LIBS the external libraries it uses.

set(SCANPLAN_WARNINGS -Wall -Wextra -Werror -Wno-missing-field-initializers)

# Precompiled headers (SCANPLAN_PCH): the third-party headers nearly every
# source includes (Eigen, nlohmann/json, fmt; gtest in tests; CLI11 in the
# CLI). Parsing them is much of a file's front end; the PCH saves about a
# tenth of the build, which is most of CI. A source must still include what
# it uses: the PCH hides a missing include, which -DSCANPLAN_PCH=OFF shows.
set(SCANPLAN_PCH_HEADERS <algorithm> <cmath> <cstdint> <filesystem> <functional> <map>
    <memory> <optional> <string> <string_view> <unordered_map> <utility> <vector>
    <Eigen/Core> <Eigen/Geometry> <fmt/format.h> <nlohmann/json.hpp>)
set(SCANPLAN_PCH_TEST_HEADERS <gtest/gtest.h> <gmock/gmock.h>)

# scanplan_precompile_headers(TARGET [TEST] [CLI] [REUSE_FROM OTHER]): gives
# TARGET the PCH (with gtest for TEST, CLI11 for CLI), or OTHER's when their
# flags are the same (the one-source test executables of tests/).
function(scanplan_precompile_headers target)
  cmake_parse_arguments(ARG "TEST;CLI" "REUSE_FROM" "" ${ARGN})
  if(NOT SCANPLAN_PCH)
    return()
  endif()
  if(ARG_REUSE_FROM)
    target_precompile_headers(${target} REUSE_FROM ${ARG_REUSE_FROM})
    return()
  endif()
  set(headers ${SCANPLAN_PCH_HEADERS})
  if(ARG_TEST)
    list(APPEND headers ${SCANPLAN_PCH_TEST_HEADERS})
  endif()
  if(ARG_CLI)
    list(APPEND headers <CLI/CLI.hpp>)
  endif()
  target_precompile_headers(${target} PRIVATE ${headers})
endfunction()

function(scanplan_apply_flags target)
  target_compile_options(${target} PRIVATE ${SCANPLAN_WARNINGS})
  target_compile_features(${target} PUBLIC cxx_std_20)
  if(SCANPLAN_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined
                                             -fno-sanitize-recover=undefined
                                             -fno-omit-frame-pointer)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
  if(SCANPLAN_FUZZ)
    # Coverage counters for libFuzzer in every object; the fuzz/ targets link the
    # fuzzer itself, the tests link only the sanitizer runtime's no-op hooks.
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

function(scanplan_module NAME)
  cmake_parse_arguments(ARG "" "" "DEPS;LIBS;TEST_LIBS" ${ARGN})
  file(GLOB all_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
  file(GLOB test_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc")
  set(lib_sources ${all_sources})
  if(test_sources)
    list(REMOVE_ITEM lib_sources ${test_sources})
  endif()

  set(target scanplan_${NAME})
  set(deps)
  foreach(dep IN LISTS ARG_DEPS)
    list(APPEND deps scanplan_${dep})
  endforeach()
  if(lib_sources)
    add_library(${target} STATIC ${lib_sources})
    target_include_directories(${target} PUBLIC "${PROJECT_SOURCE_DIR}/src")
    target_link_libraries(${target} PUBLIC ${deps} ${ARG_LIBS})
    scanplan_apply_flags(${target})
    if(NOT NAME STREQUAL "util")  # util, below geometry, has no Eigen (and few sources)
      scanplan_precompile_headers(${target})
    endif()
  else()  # header-only module
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE "${PROJECT_SOURCE_DIR}/src")
    target_link_libraries(${target} INTERFACE ${deps} ${ARG_LIBS})
  endif()
  add_library(scanplan::${NAME} ALIAS ${target})

  if(SCANPLAN_BUILD_TESTS AND test_sources)
    set(no_pch)
    if(NAME STREQUAL "util")
      set(no_pch NO_PCH)
    endif()
    scanplan_test(${target}_test SOURCES ${test_sources} LIBS ${target} ${ARG_TEST_LIBS} ${no_pch})
  endif()
endfunction()

# scanplan_test(NAME SOURCES ... LIBS ... [LABELS ...] [PCH_FROM OTHER] [NO_PCH] [COST N]):
# a GoogleTest executable registered with CTest; LABELS (e.g. "slow") select it with
# `ctest -L` / `ctest -LE`; PCH_FROM reuses another test's precompiled headers (same
# flags); NO_PCH for a test that cannot see the PCH's headers (no Eigen); COST
# orders it among the others (below).
function(scanplan_test NAME)
  cmake_parse_arguments(ARG "NO_PCH" "PCH_FROM;COST" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${NAME} ${ARG_SOURCES})
  target_link_libraries(${NAME} PRIVATE ${ARG_LIBS} GTest::gmock GTest::gtest_main)
  target_compile_definitions(${NAME} PRIVATE
      SCANPLAN_SHARED_DATA_DIR="${SCANPLAN_SHARED_DATA_DIR}"
      SCANPLAN_TEST_DATA_DIR="${SCANPLAN_TEST_DATA_DIR}"
      SCANPLAN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  scanplan_apply_flags(${NAME})
  target_compile_options(${NAME} PRIVATE ${SCANPLAN_TEST_CXX_FLAGS})
  if(ARG_PCH_FROM)
    scanplan_precompile_headers(${NAME} REUSE_FROM ${ARG_PCH_FROM})
  elseif(NOT ARG_NO_PCH)
    scanplan_precompile_headers(${NAME} TEST)
  endif()
  # Every test has a time limit, so one hang cannot spend CI's budget:
  # 20 minutes (a sanitizer build runs several times slower), 40 for the
  # "slow" ones that run COLMAP.
  # COST: CTest starts the costliest first, so the minutes-long COLMAP
  # tests overlap the many short ones instead of running last, alone (on a
  # fresh clone there is no timing history to order by).
  set(timeout 1200)
  set(cost 1)
  if("slow" IN_LIST ARG_LABELS)
    set(timeout 2400)
    set(cost 1000)
  endif()
  if(ARG_COST)
    set(cost ${ARG_COST})
  endif()
  set(properties ENVIRONMENT "OMP_NUM_THREADS=2" TIMEOUT ${timeout} COST ${cost})
  if(ARG_LABELS)
    list(APPEND properties LABELS "${ARG_LABELS}")
  endif()
  gtest_discover_tests(${NAME} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
endfunction()
