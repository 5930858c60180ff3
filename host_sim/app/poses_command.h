// `hybridloc-sim poses`: random free robot poses of a world, one "x_mm y_mm theta_deg" line each
// (poses_command.cpp), for checks that drive the firmware at places of their own.
#pragma once

namespace hybridloc::sim {

// argv: the options after "poses". Exit code: 0 written, 2 usage or file errors, 1 no free pose.
int run_poses(int argc, char** argv);

}  // namespace hybridloc::sim
