# Header-only basics shared by the firmware layers: Status, Result, Span, StaticVector.
add_library(hybridloc_base INTERFACE)
target_include_directories(hybridloc_base INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
