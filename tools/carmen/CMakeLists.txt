# hybridloc-carmen: the fine-pose stage on public CARMEN laser logs with
# ground-truth relations (Kümmerle et al. 2009), beside PCL's ICP.
# Host code: the standard library is allowed. PCL is an optional dependency of
# this tool only; it is never seen by algo or the firmware.
find_package(ZLIB QUIET)
# PCL's registration pulls VTK in as an optional dependency of pcl_2d; Debian's VTK config
# then fails the generate step (VTK::mpi needs MPI::MPI_C, a C-language target this
# CXX-only project cannot find). The ICP peer needs no VTK: keep it out.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK TRUE)
find_package(PCL QUIET COMPONENTS common registration)

add_library(hybridloc_carmen STATIC
  src/text_fields.cpp
  src/log_reader.cpp
  src/relations.cpp
  src/scan_points.cpp
  src/stats.cpp
  src/fine_pose_aligner.cpp
  src/eval.cpp
  src/eval_output.cpp
  src/report.cpp
  src/eval_cli.cpp
)
target_include_directories(hybridloc_carmen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# host_sim: the host reports' SVG writer and order statistics (hybridloc/sim/svg.h, stats.h).
target_link_libraries(hybridloc_carmen PUBLIC hybridloc_algo hybridloc_host_sim PRIVATE hybridloc_warnings)
if(ZLIB_FOUND)
  target_compile_definitions(hybridloc_carmen PRIVATE HYBRIDLOC_CARMEN_HAVE_ZLIB)
  target_link_libraries(hybridloc_carmen PRIVATE ZLIB::ZLIB)
endif()

# The PCL peer lives in its own library that sees neither algo nor its Eigen
# assertion hook: PCL brings its own Eigen use. Without PCL a stub says the
# peer is unavailable (chosen by what is linked, no #ifdef in the callers).
if(PCL_FOUND)
  add_library(hybridloc_carmen_peer STATIC src/pcl_icp.cpp)
  target_include_directories(hybridloc_carmen_peer SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(hybridloc_carmen_peer PRIVATE ${PCL_DEFINITIONS})
  target_link_libraries(hybridloc_carmen_peer PRIVATE ${PCL_LIBRARIES} hybridloc_warnings)
  # GCC 12 sees Eigen's SSE loads of PCL's 3-float vectors as out of bounds (inside
  # system headers, instantiated here): a false positive, off for this file only.
  target_compile_options(hybridloc_carmen_peer PRIVATE -Wno-array-bounds)
  message(STATUS "hybridloc-carmen: PCL ${PCL_VERSION} ICP peer enabled")
else()
  add_library(hybridloc_carmen_peer STATIC src/pcl_icp_missing.cpp)
  target_link_libraries(hybridloc_carmen_peer PRIVATE hybridloc_warnings)
  message(STATUS "hybridloc-carmen: PCL not found, the ICP peer is reported as unavailable")
endif()
# Only header-only parts of algo (geometry.h, with base's math.h) are used by the peer: include path,
# no link. Likewise host_sim's order statistics (stats.h, declarations only, through eval.h).
target_include_directories(hybridloc_carmen_peer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${PROJECT_SOURCE_DIR}/algo/include ${PROJECT_SOURCE_DIR}/base/include ${PROJECT_SOURCE_DIR}/host_sim/include)
target_link_libraries(hybridloc_carmen PUBLIC hybridloc_carmen_peer)

add_executable(hybridloc-carmen app/main.cpp)
target_link_libraries(hybridloc-carmen PRIVATE hybridloc_carmen hybridloc_warnings)
