# CppUTest suites. Every *.cpp under algo/ goes into the algo test binary (built
# for aarch64 too); host_sim/ suites need the host programs.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPPUTEST REQUIRED IMPORTED_TARGET cpputest)

set(HYBRIDLOC_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "The shared real data")

add_library(hybridloc_test_support STATIC support/heap_guard.cpp support/skip.cpp support/synthetic_scene.cpp
  support/synthetic_stereo.cpp)
target_include_directories(hybridloc_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hybridloc_test_support PUBLIC PkgConfig::CPPUTEST hybridloc_algo PRIVATE hybridloc_warnings)
target_compile_definitions(hybridloc_test_support PUBLIC
  HYBRIDLOC_SHARED_DATA_DIR="${HYBRIDLOC_SHARED_DATA_DIR}" HYBRIDLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HYBRIDLOC_PCA_EIGENSPACE_PATH="${HYBRIDLOC_PCA_EIGENSPACE_PATH}")

file(GLOB ALGO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/algo/*.cpp)
add_executable(hybridloc_algo_tests main.cpp ${ALGO_TEST_SOURCES})
target_link_libraries(hybridloc_algo_tests PRIVATE hybridloc_test_support hybridloc_algo hybridloc_warnings)
add_test(NAME algo COMMAND hybridloc_algo_tests)

if(TARGET hybridloc_hal)
  file(GLOB HAL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/hal/*.cpp)
  if(HAL_TEST_SOURCES)
    add_executable(hybridloc_hal_tests main.cpp ${HAL_TEST_SOURCES})
    target_link_libraries(hybridloc_hal_tests PRIVATE hybridloc_test_support hybridloc_hal hybridloc_warnings)
    add_test(NAME hal COMMAND hybridloc_hal_tests)
  endif()
endif()

if(TARGET hybridloc_firmware)
  file(GLOB FIRMWARE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/firmware/*.cpp)
  if(FIRMWARE_TEST_SOURCES)
    add_executable(hybridloc_firmware_tests main.cpp ${FIRMWARE_TEST_SOURCES})
    target_link_libraries(hybridloc_firmware_tests PRIVATE hybridloc_test_support hybridloc_firmware hybridloc_warnings)
    target_link_libraries(hybridloc_firmware_tests PRIVATE hybridloc_fw_files)
    add_test(NAME firmware COMMAND hybridloc_firmware_tests)
  endif()
endif()

# The mapping layer (recordings, the map builder): no simulator needed, so also where only host_sim's
# library is built (the aarch64 preset).
if(TARGET hybridloc_mapping)
  file(GLOB MAPPING_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mapping/*.cpp)
  add_executable(hybridloc_mapping_tests main.cpp ${MAPPING_TEST_SOURCES})
  target_link_libraries(hybridloc_mapping_tests PRIVATE hybridloc_test_support hybridloc_mapping hybridloc_warnings)
  add_test(NAME mapping COMMAND hybridloc_mapping_tests)
endif()

if(HYBRIDLOC_BUILD_HOST)
  file(GLOB SIM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/host_sim/*.cpp)
  if(SIM_TEST_SOURCES)
    add_executable(hybridloc_sim_tests main.cpp ${SIM_TEST_SOURCES})
    target_link_libraries(hybridloc_sim_tests PRIVATE hybridloc_test_support hybridloc_host_sim hybridloc_warnings)
    target_link_libraries(hybridloc_sim_tests PRIVATE hybridloc_carmen)
    add_test(NAME host_sim COMMAND hybridloc_sim_tests)
  endif()
  # Contract tests: real hal drivers over socketpairs and pseudo-terminals against
  # the simulated devices of host_sim that speak the same wire protocols.
  file(GLOB CONTRACT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/contract/*.cpp)
  if(CONTRACT_TEST_SOURCES AND TARGET hybridloc_hal)
    add_executable(hybridloc_contract_tests main.cpp ${CONTRACT_TEST_SOURCES})
    target_link_libraries(hybridloc_contract_tests PRIVATE hybridloc_test_support hybridloc_host_sim hybridloc_hal
                          hybridloc_warnings)
    # Tests of real devices (groups RealDevice*: /dev/video0, vcan0) skip where the device is absent
    # (support/skip.h); each has its own ctest entry so that ctest lists it as skipped, not passed.
    add_test(NAME contract COMMAND hybridloc_contract_tests -xg RealDevice)
    foreach(group RealDeviceV4l2 RealDeviceVcan)
      add_test(NAME contract_${group} COMMAND hybridloc_contract_tests -sg ${group})
    endforeach()
  endif()
endif()

# host_sim/test_help_e2e.cpp runs every hybridloc-* program of this build (cmake/version.cmake finds
# them) with --help, -h and --version.
if(TARGET hybridloc_sim_tests)
  hybridloc_programs(HYBRIDLOC_PROGRAM_TARGETS)
  set(HYBRIDLOC_PROGRAM_PATHS "")
  foreach(program IN LISTS HYBRIDLOC_PROGRAM_TARGETS)
    list(APPEND HYBRIDLOC_PROGRAM_PATHS "$<TARGET_FILE:${program}>")
  endforeach()
  list(JOIN HYBRIDLOC_PROGRAM_PATHS ":" HYBRIDLOC_PROGRAM_PATHS)
  set_property(SOURCE host_sim/test_help_e2e.cpp APPEND PROPERTY COMPILE_DEFINITIONS
               HYBRIDLOC_PROGRAMS="${HYBRIDLOC_PROGRAM_PATHS}" HYBRIDLOC_EXPECTED_VERSION="${PROJECT_VERSION}")
  add_dependencies(hybridloc_sim_tests ${HYBRIDLOC_PROGRAM_TARGETS})
endif()

# The labelling page in a real browser (tests/browser/test_label_page.py: headless Chromium by Selenium,
# Debian's python3-selenium, so Debian's python3 first). Without chromium, chromedriver or selenium
# (scripts/deps.sh browser) its browser tests report themselves skipped and the server's run alone.
if(HYBRIDLOC_BUILD_HOST AND HYBRIDLOC_HAVE_LABEL_PAGE AND TARGET hybridloc-map AND TARGET hybridloc-sim
   AND TARGET hybridloc-fw)
  find_program(HYBRIDLOC_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_program(HYBRIDLOC_PYTHON3 python3)
  if(HYBRIDLOC_PYTHON3)
    add_test(NAME browser COMMAND ${HYBRIDLOC_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/browser/test_label_page.py
             --map $<TARGET_FILE:hybridloc-map> --sim $<TARGET_FILE:hybridloc-sim> --fw $<TARGET_FILE:hybridloc-fw>)
    set_tests_properties(browser PROPERTIES TIMEOUT 900)
  endif()
endif()

# A test binary exits support/skip.h's kSkipExitCode when every test it ran skipped.
get_property(HYBRIDLOC_TESTS DIRECTORY PROPERTY TESTS)
if(HYBRIDLOC_TESTS)
  set_tests_properties(${HYBRIDLOC_TESTS} PROPERTIES SKIP_RETURN_CODE 77)
endif()
