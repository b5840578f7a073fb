# Google Benchmark executables: one per *_bench.cc. They print figures; nothing is asserted.
file(GLOB bench_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc")
foreach(source IN LISTS bench_sources)
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${SCANPLAN_ALL_MODULES}
                                        benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE SCANPLAN_SHARED_DATA_DIR="${SCANPLAN_SHARED_DATA_DIR}")
  scanplan_apply_flags(${name})
endforeach()
