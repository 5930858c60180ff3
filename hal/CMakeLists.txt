# hal: device protocols. Pure codecs (byte spans in, frames out) now; Linux drivers later.
# Sees base only: never algo. No heap, no exceptions, no RTTI.
set(HYBRIDLOC_HAL_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/can_frame.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/can_error.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/candump.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/canopen.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/canopen_sdo.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/canopen_sdo_client.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/canopen_pdo.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/cia402.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/cia402_bringup.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/cia402_pp_move.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/lms2xx.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/lms2xx_scan.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/lms2xx_parser.cpp
)
add_library(hybridloc_hal STATIC ${HYBRIDLOC_HAL_SOURCES})
target_include_directories(hybridloc_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hybridloc_hal
  PUBLIC hybridloc_base
  PRIVATE hybridloc_warnings hybridloc_firmware_flags)
