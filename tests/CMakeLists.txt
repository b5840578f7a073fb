# Cross-module and end-to-end tests. Each *_test.cc here is its own executable.
file(GLOB cross_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc")
foreach(source IN LISTS cross_tests)
  get_filename_component(name ${source} NAME_WE)
  # "slow": minutes in the Release build, several times that under the
  # sanitizers, so only the Release run has them (CI runs them there):
  # recon_*, scan_loop_*, next_*, cli_scan_test and cli_view_test run COLMAP
  # on photos; cli_flags_test runs the CLI about 450 times.
  set(labels)
  set(cost)
  if(name MATCHES "^(recon|scan_loop|next)_|^cli_(flags|scan|view)_test$")
    set(labels slow)
  elseif(name STREQUAL "cli_export_test")  # the castle's six formats: minutes under the sanitizers
    set(cost COST 500)
  endif()
  # One test here compiles the precompiled headers; the others, built with
  # the same flags, reuse them.
  set(pch_from)
  if(first_cross_test)
    set(pch_from PCH_FROM ${first_cross_test})
  else()
    set(first_cross_test ${name})
  endif()
  scanplan_test(${name} SOURCES ${source} LIBS ${SCANPLAN_ALL_MODULES} LABELS ${labels} ${pch_from} ${cost})
  # CLI tests run the built binary.
  add_dependencies(${name} scanplan)
  target_compile_definitions(${name} PRIVATE SCANPLAN_CLI="$<TARGET_FILE:scanplan>"
                                           SCANPLAN_VERSION_FOR_TESTS="${PROJECT_VERSION}")
endforeach()

# The end-to-end test's three parts (scan_loop_e2e_test.cc): the
# uninterrupted scan sets up the work folder that the killed-and-resumed run
# and the QGroundControl-like baseline copy, so CTest runs it first and those
# two after it, in parallel. gtest_discover_tests names the tests only when
# CTest starts, so their fixture properties come from a file CTest reads
# after its list (an unknown name there is an error, not a silent skip).
set(e2e_fixtures "${CMAKE_CURRENT_BINARY_DIR}/scan_loop_e2e_fixtures.cmake")
file(WRITE "${e2e_fixtures}"
  "set_tests_properties(ScanLoopE2eTest.UninterruptedRunImprovesCoverageSafely\n"
  "  PROPERTIES FIXTURES_SETUP scan_loop_e2e)\n"
  "set_tests_properties(ScanLoopE2eTest.AKilledRunResumesToTheSameFiles\n"
  "  ScanLoopE2eTest.TheQGroundControlLikeBaselineOverTheFinishedFolder\n"
  "  PROPERTIES FIXTURES_REQUIRED scan_loop_e2e)\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${e2e_fixtures}")
