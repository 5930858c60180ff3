// `hybridloc-sim render`: one rendered stereo view into PNG files (render_command.cpp).
#pragma once

namespace hybridloc::sim {

// argv: the options after "render". Exit code: 0 written, 2 usage or file errors.
int run_render(int argc, char** argv);

}  // namespace hybridloc::sim
