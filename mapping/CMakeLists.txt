# mapping: the mapper's host side. Recordings (the file format), the scan graph, computed node regions
# and the map builder (a map image's content from a recording alone). Host code: may allocate and use
# the standard library. Knows no simulator: links algo and base only (host_sim produces recordings and
# links this layer, never the other way round).
file(GLOB MAPPING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hybridloc_mapping STATIC ${MAPPING_SOURCES})
target_include_directories(hybridloc_mapping PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                             PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(hybridloc_mapping PUBLIC hybridloc_algo hybridloc_base PRIVATE hybridloc_warnings)
