# libFuzzer targets for the hal decoders, the algo map image decoder and the host text formats (world
# files, CARMEN logs and relations, the mapping layer's recording files). Needs clang (-fsanitize=fuzzer,address,undefined).
#
# Two ways in:
#   - standalone (what scripts/fuzz.sh does):  cmake -S fuzz -B build/fuzz -DCMAKE_CXX_COMPILER=clang++-14
#   - from the top level, once it has:  if(HYBRIDLOC_BUILD_FUZZERS) add_subdirectory(fuzz) endif()
#     configured with -DHYBRIDLOC_BUILD_FUZZERS=ON and a clang compiler.
# The hal sources (and the algo sources the map image needs, and the readers of the text formats) are
# compiled again here, instrumented; the firmware and host builds are untouched.
cmake_minimum_required(VERSION 3.22)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(hybridloc_fuzz LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  set(HYBRIDLOC_BUILD_FUZZERS ON CACHE BOOL "Build the libFuzzer targets (clang only)")
endif()
option(HYBRIDLOC_BUILD_FUZZERS "Build the libFuzzer targets (clang only)" OFF)
if(NOT HYBRIDLOC_BUILD_FUZZERS)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HYBRIDLOC_BUILD_FUZZERS needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                      "configure with -DCMAKE_CXX_COMPILER=clang++-14")
endif()

get_filename_component(HYBRIDLOC_FUZZ_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)
file(GLOB HYBRIDLOC_FUZZ_HAL_SOURCES CONFIGURE_DEPENDS ${HYBRIDLOC_FUZZ_ROOT}/hal/src/*.cpp)

option(HYBRIDLOC_WERROR "Treat compiler warnings as errors (scripts/fuzz.sh turns it on)" OFF)
set(HYBRIDLOC_FUZZ_FLAGS -g -O1 -fno-omit-frame-pointer -fno-sanitize-recover=all -fno-exceptions -fno-rtti
                         -Wall -Wextra $<$<BOOL:${HYBRIDLOC_WERROR}>:-Werror>)

add_library(hybridloc_hal_fuzz STATIC ${HYBRIDLOC_FUZZ_HAL_SOURCES})
target_include_directories(hybridloc_hal_fuzz PUBLIC ${HYBRIDLOC_FUZZ_ROOT}/hal/include
                                                     ${HYBRIDLOC_FUZZ_ROOT}/base/include)
target_compile_options(hybridloc_hal_fuzz PRIVATE ${HYBRIDLOC_FUZZ_FLAGS}
                                                  -fsanitize=fuzzer-no-link,address,undefined)

# The map image decoder and what it fills: the map model and its grid images (fuzz_map_image;
# none of them uses Eigen). tests/ for the header-only map comparison.
add_library(hybridloc_algo_map_fuzz STATIC ${HYBRIDLOC_FUZZ_ROOT}/algo/src/map_image.cpp
                                           ${HYBRIDLOC_FUZZ_ROOT}/algo/src/map_model.cpp
                                           ${HYBRIDLOC_FUZZ_ROOT}/algo/src/grid_image.cpp)
target_include_directories(hybridloc_algo_map_fuzz PUBLIC ${HYBRIDLOC_FUZZ_ROOT}/algo/include
                                                          ${HYBRIDLOC_FUZZ_ROOT}/base/include
                                                          ${HYBRIDLOC_FUZZ_ROOT}/tests)
target_compile_options(hybridloc_algo_map_fuzz PRIVATE ${HYBRIDLOC_FUZZ_FLAGS}
                                                       -fsanitize=fuzzer-no-link,address,undefined)

set(HYBRIDLOC_FUZZ_TARGETS
  fuzz_candump_parse
  fuzz_can_record
  fuzz_sdo_response
  fuzz_emcy_heartbeat
  fuzz_lms_parser
  fuzz_lms_scan
  fuzz_pgm_header
  fuzz_map_image
)
# The readers of the host text formats: host code (the standard library), header-only algo parts.
add_library(hybridloc_text_fuzz STATIC
  ${HYBRIDLOC_FUZZ_ROOT}/host_sim/src/world_file.cpp
  ${HYBRIDLOC_FUZZ_ROOT}/host_sim/src/world.cpp
  ${HYBRIDLOC_FUZZ_ROOT}/tools/carmen/src/text_fields.cpp
  ${HYBRIDLOC_FUZZ_ROOT}/tools/carmen/src/log_reader.cpp
  ${HYBRIDLOC_FUZZ_ROOT}/tools/carmen/src/relations.cpp
  ${HYBRIDLOC_FUZZ_ROOT}/tools/carmen/src/scan_points.cpp)
target_include_directories(hybridloc_text_fuzz PUBLIC ${HYBRIDLOC_FUZZ_ROOT}/host_sim/include
  ${HYBRIDLOC_FUZZ_ROOT}/tools/carmen/include ${HYBRIDLOC_FUZZ_ROOT}/algo/include ${HYBRIDLOC_FUZZ_ROOT}/base/include
  PRIVATE ${HYBRIDLOC_FUZZ_ROOT}/host_sim/src ${HYBRIDLOC_FUZZ_ROOT}/tools/carmen/src)
target_compile_options(hybridloc_text_fuzz PRIVATE ${HYBRIDLOC_FUZZ_FLAGS}
                                                   -fsanitize=fuzzer-no-link,address,undefined)
list(APPEND HYBRIDLOC_FUZZ_TARGETS fuzz_world_file fuzz_carmen_log fuzz_carmen_relations fuzz_recording_file)
# The mapping layer's recording file reader (host code; header-only algo parts, no simulator).
add_library(hybridloc_mapping_fuzz STATIC ${HYBRIDLOC_FUZZ_ROOT}/mapping/src/recording_file.cpp)
target_include_directories(hybridloc_mapping_fuzz PUBLIC ${HYBRIDLOC_FUZZ_ROOT}/mapping/include
  ${HYBRIDLOC_FUZZ_ROOT}/algo/include ${HYBRIDLOC_FUZZ_ROOT}/base/include)
target_compile_options(hybridloc_mapping_fuzz PRIVATE ${HYBRIDLOC_FUZZ_FLAGS}
                                                      -fsanitize=fuzzer-no-link,address,undefined)

# The firmware program's line framing (firmware/app/line_framer.cpp: no dependencies).
add_library(hybridloc_line_framer_fuzz STATIC ${HYBRIDLOC_FUZZ_ROOT}/firmware/app/line_framer.cpp)
target_include_directories(hybridloc_line_framer_fuzz PUBLIC ${HYBRIDLOC_FUZZ_ROOT}/firmware/app)
target_compile_options(hybridloc_line_framer_fuzz PRIVATE ${HYBRIDLOC_FUZZ_FLAGS}
                                                          -fsanitize=fuzzer-no-link,address,undefined)
list(APPEND HYBRIDLOC_FUZZ_TARGETS fuzz_line_framer)
# The firmware's command interface (JSON request and answer) and the robot config parser: no heap,
# header-only algo/hal parts.
add_library(hybridloc_firmware_fuzz STATIC ${HYBRIDLOC_FUZZ_ROOT}/firmware/src/json_request.cpp
                                           ${HYBRIDLOC_FUZZ_ROOT}/firmware/src/json_writer.cpp
                                           ${HYBRIDLOC_FUZZ_ROOT}/firmware/src/robot_config.cpp)
target_include_directories(hybridloc_firmware_fuzz PUBLIC ${HYBRIDLOC_FUZZ_ROOT}/firmware/include
  ${HYBRIDLOC_FUZZ_ROOT}/algo/include ${HYBRIDLOC_FUZZ_ROOT}/hal/include ${HYBRIDLOC_FUZZ_ROOT}/base/include)
target_compile_options(hybridloc_firmware_fuzz PRIVATE ${HYBRIDLOC_FUZZ_FLAGS}
                                                       -fsanitize=fuzzer-no-link,address,undefined)
list(APPEND HYBRIDLOC_FUZZ_TARGETS fuzz_json_request fuzz_robot_config)

foreach(t IN LISTS HYBRIDLOC_FUZZ_TARGETS)
  add_executable(${t} ${CMAKE_CURRENT_SOURCE_DIR}/${t}.cpp)
  target_include_directories(${t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${t} PRIVATE ${HYBRIDLOC_FUZZ_FLAGS} -fsanitize=fuzzer,address,undefined)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${t} PRIVATE hybridloc_hal_fuzz hybridloc_text_fuzz)
endforeach()
target_link_libraries(fuzz_map_image PRIVATE hybridloc_algo_map_fuzz)
target_link_libraries(fuzz_recording_file PRIVATE hybridloc_mapping_fuzz)
target_link_libraries(fuzz_line_framer PRIVATE hybridloc_line_framer_fuzz)
target_link_libraries(fuzz_json_request PRIVATE hybridloc_firmware_fuzz)
target_link_libraries(fuzz_robot_config PRIVATE hybridloc_firmware_fuzz)
