# hybridloc-ptu: the technician's pan/tilt tool over CAN (SocketCAN or the in-process simulator).
# A library (the whole tool behind run_ptu()) and a thin main.
add_library(hybridloc_ptu STATIC ptu.cpp tracing_can_bus.cpp)
target_include_directories(hybridloc_ptu PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# --sim: the sim board's pan/tilt wiring (firmware/boards/sim_pan_tilt.h).
target_link_libraries(hybridloc_ptu PUBLIC hybridloc_hal hybridloc_host_sim hybridloc_sim_pan_tilt
                      PRIVATE hybridloc_warnings)
add_executable(hybridloc-ptu main.cpp)
target_link_libraries(hybridloc-ptu PRIVATE hybridloc_ptu hybridloc_warnings)

# The end-to-end test (tests/contract/test_ptu_e2e.cpp) runs the built binary. The contract test
# target is defined later (tests/ is added after tools/), so attach the path at the end of configure.
function(hybridloc_ptu_attach_e2e)
  if(TARGET hybridloc_contract_tests)
    target_compile_definitions(hybridloc_contract_tests PRIVATE
      HYBRIDLOC_PTU_BINARY="$<TARGET_FILE:hybridloc-ptu>")
    add_dependencies(hybridloc_contract_tests hybridloc-ptu)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL hybridloc_ptu_attach_e2e)
