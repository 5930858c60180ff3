# hybridloc-vision: keypoints, matching, object outline (RANSAC homography) and stereo depth on
# picture files. A library (the whole tool behind run_vision()) and a thin main.
add_library(hybridloc_vision STATIC vision.cpp cli_args.cpp feature_extractor.cpp matching.cpp homography.cpp
  opencv_xml.cpp json_writer.cpp disparity_eval.cpp)
target_include_directories(hybridloc_vision PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hybridloc_vision PUBLIC hybridloc_host_sim hybridloc_algo PRIVATE hybridloc_warnings)
target_compile_definitions(hybridloc_vision PRIVATE HYBRIDLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(hybridloc-vision main.cpp)
target_link_libraries(hybridloc-vision PRIVATE hybridloc_vision hybridloc_warnings)

# The tool's tests (tests/host_sim/test_vision_*.cpp) call the library and run the binary. The
# test target is defined later (tests/ is added after tools/): attach at the end of configure.
function(hybridloc_vision_attach_tests)
  if(TARGET hybridloc_sim_tests)
    target_link_libraries(hybridloc_sim_tests PRIVATE hybridloc_vision)
    target_compile_definitions(hybridloc_sim_tests PRIVATE HYBRIDLOC_VISION_BINARY="$<TARGET_FILE:hybridloc-vision>")
    add_dependencies(hybridloc_sim_tests hybridloc-vision)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL hybridloc_vision_attach_tests)
