file(GLOB app_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
add_executable(scanplan ${app_sources})
target_link_libraries(scanplan PRIVATE ${SCANPLAN_ALL_MODULES} CLI11::CLI11
                                       nlohmann_json::nlohmann_json)
target_compile_definitions(scanplan PRIVATE SCANPLAN_VERSION="${PROJECT_VERSION}")
scanplan_apply_flags(scanplan)
scanplan_precompile_headers(scanplan CLI)

# The viewer page (viewer/): three.js and our code bundled by esbuild from
# the npm packages scripts/install_deps.sh installs there (npm ci), into
# build/viewer/; `scanplan view` copies it next to the data it writes.
find_program(NODE_EXECUTABLE node REQUIRED)
set(viewer_source "${PROJECT_SOURCE_DIR}/viewer")
set(viewer_dist "${PROJECT_BINARY_DIR}/viewer")
file(GLOB viewer_inputs CONFIGURE_DEPENDS "${viewer_source}/src/*.js" "${viewer_source}/*.html"
     "${viewer_source}/*.css" "${viewer_source}/build.mjs" "${viewer_source}/package-lock.json")
add_custom_command(OUTPUT "${viewer_dist}/viewer.js" "${viewer_dist}/index.html"
  COMMAND ${NODE_EXECUTABLE} "${viewer_source}/build.mjs" "${viewer_dist}"
  DEPENDS ${viewer_inputs}
  COMMENT "Bundling the viewer page (three.js, esbuild) into ${viewer_dist}"
  VERBATIM)
add_custom_target(viewer_page ALL DEPENDS "${viewer_dist}/viewer.js" "${viewer_dist}/index.html")
add_dependencies(scanplan viewer_page)
target_compile_definitions(scanplan PRIVATE SCANPLAN_VIEWER_DIST="${viewer_dist}")
