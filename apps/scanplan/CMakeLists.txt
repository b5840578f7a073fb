file(GLOB app_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cc")
add_executable(scanplan ${app_sources})
target_link_libraries(scanplan PRIVATE ${SCANPLAN_ALL_MODULES} CLI11::CLI11
                                       nlohmann_json::nlohmann_json)
target_compile_definitions(scanplan PRIVATE SCANPLAN_VERSION="${PROJECT_VERSION}")
scanplan_apply_flags(scanplan)
