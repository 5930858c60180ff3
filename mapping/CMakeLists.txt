# mapping: the mapper's host side. Recordings (the text file format and MCAP files), the labels file,
# the scan graph, computed node regions and the map builder (a map image's content from a recording
# alone). Host code: may allocate and use the standard library. Knows no simulator: links algo, base
# and hal (its allocation-free MCAP reader, CDR decoders and file source); host_sim produces recordings
# and links this layer, never the other way round.

# nlohmann-json (Debian nlohmann-json3-dev, scripts/deps.sh build group): header-only and the same for
# every architecture, so its directory alone is made visible (a cross build must not see the rest of
# the host's /usr/include).
find_path(HYBRIDLOC_NLOHMANN_JSON_DIR nlohmann/json.hpp PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH REQUIRED)
set(HYBRIDLOC_NLOHMANN_JSON_LINK_DIR ${CMAKE_BINARY_DIR}/nlohmann_json_include)
file(MAKE_DIRECTORY ${HYBRIDLOC_NLOHMANN_JSON_LINK_DIR})
if(NOT EXISTS ${HYBRIDLOC_NLOHMANN_JSON_LINK_DIR}/nlohmann)
  file(CREATE_LINK ${HYBRIDLOC_NLOHMANN_JSON_DIR}/nlohmann ${HYBRIDLOC_NLOHMANN_JSON_LINK_DIR}/nlohmann SYMBOLIC)
endif()
add_library(hybridloc_nlohmann_json INTERFACE)
target_include_directories(hybridloc_nlohmann_json SYSTEM INTERFACE ${HYBRIDLOC_NLOHMANN_JSON_LINK_DIR})

file(GLOB MAPPING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hybridloc_mapping STATIC ${MAPPING_SOURCES})
target_include_directories(hybridloc_mapping PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                             PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(hybridloc_mapping PUBLIC hybridloc_algo hybridloc_base hybridloc_hal
                      PRIVATE hybridloc_nlohmann_json hybridloc_warnings)
