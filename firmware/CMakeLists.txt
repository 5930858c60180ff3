# firmware: the localization service that runs on the robot, and the boards that wire real or
# simulated devices to it. The only layer that links both algo and hal. No heap after boot, no
# exceptions, no RTTI.
file(GLOB HYBRIDLOC_FIRMWARE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hybridloc_firmware STATIC ${HYBRIDLOC_FIRMWARE_SOURCES})
target_include_directories(hybridloc_firmware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hybridloc_firmware
  PUBLIC hybridloc_algo hybridloc_hal_core hybridloc_base
  PRIVATE hybridloc_warnings hybridloc_firmware_flags)

# The one reader of the program's input files (map, config, eigenspace, calibration): regular files
# only, opened without blocking. Used by the program and the robot board.
add_library(hybridloc_fw_files STATIC app/regular_file.cpp)
target_include_directories(hybridloc_fw_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/app)
target_link_libraries(hybridloc_fw_files PRIVATE hybridloc_warnings hybridloc_firmware_flags)

# The boards, one file each, as object libraries: what is linked into a program registers itself.
#   robot: the real drivers (SocketCAN, termios, V4L2) from a config file.
#   sim:   host_sim's simulated devices at their wire protocols (host builds only).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/boards/robot_board.cpp)
  add_library(hybridloc_board_robot OBJECT boards/robot_board.cpp)
  target_link_libraries(hybridloc_board_robot PUBLIC hybridloc_firmware hybridloc_hal_linux hybridloc_fw_files
                        PRIVATE hybridloc_warnings hybridloc_firmware_flags)
endif()
#   replay: an MCAP recording of the robot's walk (--recording), on any build.
add_library(hybridloc_board_replay OBJECT boards/replay_board.cpp boards/replay_recording.cpp
            boards/replay_devices.cpp)
target_link_libraries(hybridloc_board_replay PUBLIC hybridloc_firmware hybridloc_hal_linux
                      PRIVATE hybridloc_warnings hybridloc_firmware_flags)
if(TARGET hybridloc_host_sim)
  # The simulated pan/tilt's wiring: the sim board's and `hybridloc-ptu --sim`'s (tools/ptu).
  add_library(hybridloc_sim_pan_tilt STATIC boards/sim_pan_tilt.cpp)
  target_include_directories(hybridloc_sim_pan_tilt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/boards)
  target_link_libraries(hybridloc_sim_pan_tilt PUBLIC hybridloc_host_sim hybridloc_hal PRIVATE hybridloc_warnings)
  add_library(hybridloc_board_sim OBJECT boards/sim_board.cpp)
  target_link_libraries(hybridloc_board_sim PUBLIC hybridloc_firmware hybridloc_host_sim hybridloc_hal
                        hybridloc_sim_pan_tilt PRIVATE hybridloc_warnings)
endif()

# The program's command channels (line framing, stdio, the socket server, stop signals): a library
# so that tests/firmware can test them too.
add_library(hybridloc_fw_channels STATIC app/line_framer.cpp app/line_channel.cpp app/socket_server.cpp
            app/signals.cpp)
target_include_directories(hybridloc_fw_channels PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/app)
target_link_libraries(hybridloc_fw_channels PUBLIC hybridloc_firmware PRIVATE hybridloc_warnings
                      hybridloc_firmware_flags)

# hybridloc-fw: the service with every board this build has. The allocation counter interposes
# malloc in this program only.
add_executable(hybridloc-fw app/main.cpp app/storage.cpp app/allocation_counter.cpp app/record_file.cpp)
target_link_libraries(hybridloc-fw PRIVATE hybridloc_fw_channels hybridloc_firmware hybridloc_hal_linux
                      hybridloc_warnings hybridloc_firmware_flags)
target_link_libraries(hybridloc-fw PRIVATE hybridloc_fw_files)
# The eigenspace's default path: the source tree's (a robot install passes --eigenspace).
target_compile_definitions(hybridloc-fw PRIVATE HYBRIDLOC_PCA_EIGENSPACE_PATH="${HYBRIDLOC_PCA_EIGENSPACE_PATH}")
foreach(board robot sim replay)
  if(TARGET hybridloc_board_${board})
    target_link_libraries(hybridloc-fw PRIVATE hybridloc_board_${board})
  endif()
endforeach()

# The end-to-end test (tests/contract/test_firmware_e2e.cpp) runs the built binary; tests/ is added
# later, so attach the path at the end of configure.
function(hybridloc_fw_attach_e2e)
  if(TARGET hybridloc_contract_tests)
    target_compile_definitions(hybridloc_contract_tests PRIVATE HYBRIDLOC_FW_BINARY="$<TARGET_FILE:hybridloc-fw>")
    # tests/contract/test_firmware_record_service.cpp: the service's record mode in-process.
    target_link_libraries(hybridloc_contract_tests PRIVATE hybridloc_firmware)
    add_dependencies(hybridloc_contract_tests hybridloc-fw)
  endif()
  if(TARGET hybridloc_contract_tests)  # tests/contract/test_firmware_replay.cpp also reads the replay's index
    target_link_libraries(hybridloc_contract_tests PRIVATE hybridloc_board_replay)
    target_include_directories(hybridloc_contract_tests PRIVATE ${PROJECT_SOURCE_DIR}/firmware/boards)
  endif()
  if(TARGET hybridloc_firmware_tests)  # tests/firmware/test_line_channel.cpp, the socket peer check
    target_link_libraries(hybridloc_firmware_tests PRIVATE hybridloc_fw_channels)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL hybridloc_fw_attach_e2e)
