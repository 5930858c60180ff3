# firmware: the localization service that runs on the robot, and the boards that wire real or
# simulated devices to it. The only layer that links both algo and hal. No heap after boot, no
# exceptions, no RTTI.
file(GLOB HYBRIDLOC_FIRMWARE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hybridloc_firmware STATIC ${HYBRIDLOC_FIRMWARE_SOURCES})
target_include_directories(hybridloc_firmware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hybridloc_firmware
  PUBLIC hybridloc_algo hybridloc_hal_core hybridloc_base
  PRIVATE hybridloc_warnings hybridloc_firmware_flags)
