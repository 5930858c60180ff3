# hybridloc-bench: speed and memory figures, each beside a peer measured in the same run.
# OpenCV (optional, benchmarks only) provides the brute-force descriptor matcher peer.
find_package(OpenCV QUIET COMPONENTS core features2d)
add_executable(hybridloc-bench main.cpp bench_localize.cpp)
target_link_libraries(hybridloc-bench PRIVATE hybridloc_host_sim hybridloc_warnings)
if(OpenCV_FOUND)
  target_compile_definitions(hybridloc-bench PRIVATE HYBRIDLOC_HAVE_OPENCV)
  target_include_directories(hybridloc-bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(hybridloc-bench PRIVATE ${OpenCV_LIBS})
  message(STATUS "hybridloc-bench: OpenCV ${OpenCV_VERSION} peer enabled")
else()
  message(STATUS "hybridloc-bench: OpenCV not found, the descriptor-matching peer is skipped")
endif()
