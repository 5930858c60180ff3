# tools: host programs (benchmarks, pan/tilt tool, map tools).
add_subdirectory(bench)
add_subdirectory(carmen)
add_subdirectory(ptu)
