# hal: the hardware abstraction layer. Sees base only: never algo. No heap, no exceptions, no RTTI.
# Two targets, as ArduPilot keeps AP_HAL apart from AP_HAL_Linux:
#   hybridloc_hal_core   include/, src/: device interfaces, pure protocol codecs (byte spans in, frames
#                        out), device logic over those interfaces (CanopenPanTilt, Lms2xxScanner,
#                        ScanMerger, Rectifier, calibration files). No OS headers.
#   hybridloc_hal_linux  linux/include/, linux/src/: the Linux drivers (SocketCAN, termios, V4L2,
#                        recorded files, CLOCK_MONOTONIC). Its headers are not visible to the core.
# hybridloc_hal is both, for the programs and tests that use drivers.
file(GLOB HYBRIDLOC_HAL_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hybridloc_hal_core STATIC ${HYBRIDLOC_HAL_CORE_SOURCES})
target_include_directories(hybridloc_hal_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hybridloc_hal_core
  PUBLIC hybridloc_base
  PRIVATE hybridloc_warnings hybridloc_firmware_flags)

file(GLOB HYBRIDLOC_HAL_LINUX_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/linux/src/*.cpp)
add_library(hybridloc_hal_linux STATIC ${HYBRIDLOC_HAL_LINUX_SOURCES})
target_include_directories(hybridloc_hal_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/linux/include)
target_link_libraries(hybridloc_hal_linux
  PUBLIC hybridloc_hal_core
  PRIVATE hybridloc_warnings hybridloc_firmware_flags)

add_library(hybridloc_hal INTERFACE)
target_link_libraries(hybridloc_hal INTERFACE hybridloc_hal_core hybridloc_hal_linux)
