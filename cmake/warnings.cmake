# One warning set for the whole tree.
# -Werror is an option: off for a plain `cmake -B build` (a newer or older compiler's new warning must not
# break someone's build), on in every preset of CMakePresets.json and so in CI (scripts/test.sh,
# scripts/aarch64-test.sh; scripts/fuzz.sh passes it to its own configure).
option(HYBRIDLOC_WERROR "Treat compiler warnings as errors (on in every preset and in CI)" OFF)
add_library(hybridloc_warnings INTERFACE)
target_compile_options(hybridloc_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Woverloaded-virtual
  -Wcast-align -Wformat=2 -Wimplicit-fallthrough -Wmissing-declarations)
if(HYBRIDLOC_WERROR)
  target_compile_options(hybridloc_warnings INTERFACE -Werror)
endif()

# Firmware layers (algo, hal, firmware): no exceptions, no RTTI.
add_library(hybridloc_firmware_flags INTERFACE)
target_compile_options(hybridloc_firmware_flags INTERFACE -fno-exceptions -fno-rtti)
