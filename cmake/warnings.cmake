# One warning set for the whole tree.
add_library(hybridloc_warnings INTERFACE)
target_compile_options(hybridloc_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Werror -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual
  -Wcast-align -Wformat=2 -Wimplicit-fallthrough -Wmissing-declarations)

# Firmware layers (algo, hal, firmware): no exceptions, no RTTI.
add_library(hybridloc_firmware_flags INTERFACE)
target_compile_options(hybridloc_firmware_flags INTERFACE -fno-exceptions -fno-rtti)
