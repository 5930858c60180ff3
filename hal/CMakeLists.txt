# hal: device interfaces, pure protocol codecs (byte spans in, frames out) and Linux drivers.
# Sees base only: never algo. No heap, no exceptions, no RTTI.
# Pure codecs and device logic in src/, Linux drivers (sockets, termios, V4L2) in src/linux/.
file(GLOB HYBRIDLOC_HAL_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/linux/*.cpp)
add_library(hybridloc_hal STATIC ${HYBRIDLOC_HAL_SOURCES})
target_include_directories(hybridloc_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hybridloc_hal
  PUBLIC hybridloc_base
  PRIVATE hybridloc_warnings hybridloc_firmware_flags)
