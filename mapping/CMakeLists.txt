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

# Compressed MCAP chunks (ROS 2 bags recorded with zstd or lz4): decompressed by the host when the
# libraries are there (Debian libzstd-dev, liblz4-dev), else such chunks are named and skipped.
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(HYBRIDLOC_ZSTD QUIET IMPORTED_TARGET libzstd)
  pkg_check_modules(HYBRIDLOC_LZ4 QUIET IMPORTED_TARGET liblz4)
endif()
if(HYBRIDLOC_ZSTD_FOUND)
  target_link_libraries(hybridloc_mapping PUBLIC PkgConfig::HYBRIDLOC_ZSTD)
  target_compile_definitions(hybridloc_mapping PUBLIC HYBRIDLOC_HAVE_ZSTD)
endif()
if(HYBRIDLOC_LZ4_FOUND)
  target_link_libraries(hybridloc_mapping PUBLIC PkgConfig::HYBRIDLOC_LZ4)
  target_compile_definitions(hybridloc_mapping PUBLIC HYBRIDLOC_HAVE_LZ4)
endif()
