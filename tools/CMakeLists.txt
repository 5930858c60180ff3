# tools: host programs (benchmarks, pan/tilt tool, map tools, vision tool, ...). Every folder here
# with a CMakeLists.txt is one tool.
file(GLOB HYBRIDLOC_TOOL_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT HYBRIDLOC_TOOL_DIRS)
foreach(dir ${HYBRIDLOC_TOOL_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
