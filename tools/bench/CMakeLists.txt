# hybridloc-bench: speed and memory figures, each beside a peer measured in the same run.
# OpenCV (optional, benchmarks only) provides the brute-force descriptor matcher peer and the SIFT peer.
find_package(OpenCV QUIET COMPONENTS core features2d)
add_executable(hybridloc-bench main.cpp bench_localize.cpp bench_features.cpp)
target_link_libraries(hybridloc-bench PRIVATE hybridloc_host_sim hybridloc_warnings)
target_compile_definitions(hybridloc-bench PRIVATE HYBRIDLOC_BENCH_SHARED_DATA_DIR="${HYBRIDLOC_SHARED_DATA_DIR}"
                           HYBRIDLOC_PCA_EIGENSPACE_PATH="${HYBRIDLOC_PCA_EIGENSPACE_PATH}")
if(OpenCV_FOUND)
  target_compile_definitions(hybridloc-bench PRIVATE HYBRIDLOC_HAVE_OPENCV)
  if(OpenCV_VERSION VERSION_GREATER_EQUAL 4.4)
    # cv::SIFT lives in features2d from OpenCV 4.4 on.
    target_compile_definitions(hybridloc-bench PRIVATE HYBRIDLOC_HAVE_OPENCV_SIFT)
  endif()
  target_include_directories(hybridloc-bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(hybridloc-bench PRIVATE ${OpenCV_LIBS})
  message(STATUS "hybridloc-bench: OpenCV ${OpenCV_VERSION} peer enabled")
else()
  message(STATUS "hybridloc-bench: OpenCV not found, the descriptor-matching and SIFT peers are skipped")
endif()
