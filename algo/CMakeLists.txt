# algo: pure computation. Sees Eigen and base only: no hal, no OS headers.
file(GLOB ALGO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hybridloc_algo STATIC ${ALGO_SOURCES})
target_include_directories(hybridloc_algo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hybridloc_algo
  PUBLIC hybridloc_base Eigen3::Eigen
  PRIVATE hybridloc_warnings hybridloc_firmware_flags)
if(HYBRIDLOC_EIGEN_CHECKS)
  target_compile_definitions(hybridloc_algo PUBLIC HYBRIDLOC_EIGEN_CHECKS EIGEN_RUNTIME_NO_MALLOC)
endif()
