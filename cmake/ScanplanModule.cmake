# scanplan_module(NAME DEPS <modules...> LIBS <external targets...> [TEST_LIBS ...])
#
# Declares the module src/scanplan/<NAME>/ as the library target scanplan_<NAME>
# (alias scanplan::<NAME>). The folder is the module: every *.cc in it is a
# source, every *_test.cc beside them a GoogleTest test linked into
# scanplan_<NAME>_test. DEPS names the scanplan modules below it (DESIGN.md's
# layer table); LIBS the external libraries it uses.

set(SCANPLAN_WARNINGS -Wall -Wextra -Werror -Wno-missing-field-initializers)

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
  else()  # header-only module
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE "${PROJECT_SOURCE_DIR}/src")
    target_link_libraries(${target} INTERFACE ${deps} ${ARG_LIBS})
  endif()
  add_library(scanplan::${NAME} ALIAS ${target})

  if(SCANPLAN_BUILD_TESTS AND test_sources)
    scanplan_test(${target}_test SOURCES ${test_sources} LIBS ${target} ${ARG_TEST_LIBS})
  endif()
endfunction()

# scanplan_test(NAME SOURCES ... LIBS ... [LABELS ...]): a GoogleTest executable registered
# with CTest; LABELS (e.g. "slow") select it with `ctest -L` / `ctest -LE`.
function(scanplan_test NAME)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${NAME} ${ARG_SOURCES})
  target_link_libraries(${NAME} PRIVATE ${ARG_LIBS} GTest::gmock GTest::gtest_main)
  target_compile_definitions(${NAME} PRIVATE
      SCANPLAN_SHARED_DATA_DIR="${SCANPLAN_SHARED_DATA_DIR}"
      SCANPLAN_TEST_DATA_DIR="${SCANPLAN_TEST_DATA_DIR}"
      SCANPLAN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  scanplan_apply_flags(${NAME})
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
  set(properties ENVIRONMENT "OMP_NUM_THREADS=2" TIMEOUT ${timeout} COST ${cost})
  if(ARG_LABELS)
    list(APPEND properties LABELS "${ARG_LABELS}")
  endif()
  gtest_discover_tests(${NAME} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
endfunction()
