# Cross-module and end-to-end tests. Each *_test.cc here is its own executable.
file(GLOB cross_tests CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc")
foreach(source IN LISTS cross_tests)
  get_filename_component(name ${source} NAME_WE)
  # recon_*, scan_loop_* and next_* tests run COLMAP on photos for minutes: label "slow" (CI runs them too).
  set(labels)
  if(name MATCHES "^(recon|scan_loop|next)_|^cli_flags_test$")
    set(labels slow)
  endif()
  scanplan_test(${name} SOURCES ${source} LIBS ${SCANPLAN_ALL_MODULES} LABELS ${labels})
  # CLI tests run the built binary.
  add_dependencies(${name} scanplan)
  target_compile_definitions(${name} PRIVATE SCANPLAN_CLI="$<TARGET_FILE:scanplan>"
                                           SCANPLAN_VERSION_FOR_TESTS="${PROJECT_VERSION}")
endforeach()
