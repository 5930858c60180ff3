# host_sim: the simulated world, its sensors, the mapper's walk (it produces the mapping layer's
# recordings) and the paper's experiments. Host program code: the standard library is allowed.
file(GLOB HOST_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hybridloc_host_sim STATIC ${HOST_SIM_SOURCES})
target_include_directories(hybridloc_host_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hybridloc_host_sim PUBLIC hybridloc_algo hybridloc_mapping PRIVATE hybridloc_warnings)
# Picture files (textures, the vision tool's inputs): Debian's libstb (stb_image, stb_image_write).
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
target_link_libraries(hybridloc_host_sim PRIVATE PkgConfig::STB)
# Where the rendered camera finds the objects' pictures unless a world or the command line says.
set(HYBRIDLOC_TEXTURES_DIR "${PROJECT_SOURCE_DIR}/../shared/data/textures" CACHE PATH "Default textures directory")
target_compile_definitions(hybridloc_host_sim PRIVATE HYBRIDLOC_TEXTURES_DIR="${HYBRIDLOC_TEXTURES_DIR}"
  HYBRIDLOC_PCA_EIGENSPACE_PATH="${HYBRIDLOC_PCA_EIGENSPACE_PATH}")
if(TARGET hybridloc_hal)
  # The simulated devices speak the hal's wire protocols from the device side.
  target_link_libraries(hybridloc_host_sim PUBLIC hybridloc_hal)
endif()

file(GLOB HOST_SIM_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
if(HOST_SIM_APP_SOURCES AND HYBRIDLOC_BUILD_HOST)
  add_executable(hybridloc-sim ${HOST_SIM_APP_SOURCES})
  target_link_libraries(hybridloc-sim PRIVATE hybridloc_host_sim hybridloc_warnings)
endif()

# The end-to-end test of `hybridloc-sim generate` (tests/host_sim/test_generate_command_e2e.cpp) runs the
# built binary; the test target is defined later, so attach the path at the end of configure.
function(hybridloc_sim_attach_e2e)
  if(TARGET hybridloc_sim_tests AND TARGET hybridloc-sim)
    target_compile_definitions(hybridloc_sim_tests PRIVATE HYBRIDLOC_SIM_BINARY="$<TARGET_FILE:hybridloc-sim>")
    add_dependencies(hybridloc_sim_tests hybridloc-sim)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL hybridloc_sim_attach_e2e)
