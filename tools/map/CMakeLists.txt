# hybridloc-map: the mapper's tool for map images (build, check, info, draw, export-grid);
# docs/map-image.md. A library (the whole tool behind run_map_tool()) and a thin main.
add_library(hybridloc_map_tool STATIC map_tool.cpp map_file.cpp map_build.cpp map_info.cpp map_draw.cpp
                                      map_grid.cpp map_recording.cpp)
target_include_directories(hybridloc_map_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# --recording needs the mapping layer only; --world and --builtin record in the simulator first (host_sim).
target_link_libraries(hybridloc_map_tool PUBLIC hybridloc_algo hybridloc_mapping hybridloc_host_sim
                                         PRIVATE hybridloc_nlohmann_json hybridloc_warnings)
# `label`: the labelling page's server (label_*.cpp, the page in label_page/) on Debian's cpp-httplib;
# without it the command says it is not built in (label_missing.cpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB IMPORTED_TARGET cpp-httplib)
if(HTTPLIB_FOUND)
  pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)  # PNG for the page's images
  target_sources(hybridloc_map_tool PRIVATE label_command.cpp label_api.cpp label_http.cpp)
  target_link_libraries(hybridloc_map_tool PRIVATE PkgConfig::HTTPLIB PkgConfig::STB)
  target_compile_definitions(hybridloc_map_tool PRIVATE
    HYBRIDLOC_LABEL_PAGE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/label_page")
  set(HYBRIDLOC_HAVE_LABEL_PAGE ON CACHE INTERNAL "hybridloc-map label is built")
else()
  message(STATUS "cpp-httplib not found (scripts/deps.sh build): hybridloc-map label is not built in")
  target_sources(hybridloc_map_tool PRIVATE label_missing.cpp)
  set(HYBRIDLOC_HAVE_LABEL_PAGE OFF CACHE INTERNAL "hybridloc-map label is built")
endif()
add_executable(hybridloc-map main.cpp)
target_link_libraries(hybridloc-map PRIVATE hybridloc_map_tool hybridloc_warnings)

# The end-to-end test (tests/host_sim/test_map_tool_e2e.cpp) runs the built binary. The test
# target is defined later (tests/ is added after tools/), so attach the path at the end of configure.
function(hybridloc_map_attach_e2e)
  if(TARGET hybridloc_sim_tests)
    target_compile_definitions(hybridloc_sim_tests PRIVATE HYBRIDLOC_MAP_BINARY="$<TARGET_FILE:hybridloc-map>")
    add_dependencies(hybridloc_sim_tests hybridloc-map)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL hybridloc_map_attach_e2e)
