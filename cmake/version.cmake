# The version every program prints for --version: the project's (project() in the top-level
# CMakeLists.txt, its one home), given to each hybridloc-* executable as the compile definition
# HYBRIDLOC_VERSION, which hybridloc/base/program_options.h reads; and algo, whose map image format
# version (algo/map_image.h) each program prints beside it.
add_library(hybridloc_version INTERFACE)
target_compile_definitions(hybridloc_version INTERFACE HYBRIDLOC_VERSION="${PROJECT_VERSION}")
target_link_libraries(hybridloc_version INTERFACE hybridloc_base hybridloc_algo)

# hybridloc_programs(OUT): every executable target named hybridloc-* defined so far, in every directory.
function(hybridloc_programs out)
  set(found "")
  set(dirs ${PROJECT_SOURCE_DIR})
  while(dirs)
    list(POP_FRONT dirs dir)
    get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
    list(APPEND dirs ${subdirs})
    get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
    foreach(t IN LISTS targets)
      get_target_property(type ${t} TYPE)
      if(type STREQUAL "EXECUTABLE" AND t MATCHES "^hybridloc-")
        list(APPEND found ${t})
      endif()
    endforeach()
  endwhile()
  set(${out} ${found} PARENT_SCOPE)
endfunction()

# At the end of configure, once every directory has defined its programs, each gets the version.
function(hybridloc_attach_version)
  hybridloc_programs(programs)
  foreach(p IN LISTS programs)
    target_link_libraries(${p} PRIVATE hybridloc_version)
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL hybridloc_attach_version)
