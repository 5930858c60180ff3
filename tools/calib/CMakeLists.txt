# hybridloc-calib: stereo calibration of the camera from chessboard pairs (OpenCV's calibration, a
# host tool only), written as the OpenCV YAML the firmware reads, and a check of that file through
# hybridloc's own reader and Rectifier. Built only when OpenCV is installed (scripts/deps.sh peers).
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs calib3d)
if(OpenCV_FOUND)
  add_executable(hybridloc-calib calib.cpp)
  target_include_directories(hybridloc-calib SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(hybridloc-calib PRIVATE hybridloc_hal ${OpenCV_LIBS} hybridloc_warnings)
else()
  message(STATUS "hybridloc-calib: OpenCV not found, the calibration tool is not built")
endif()
