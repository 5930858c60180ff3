// `hybridloc-sim label-truth`: the labels a careful person would draw over a recording of the mapper's
// walk, from the simulation's object-id images (label_truth_command.cpp; label_truth.h;
// docs/programs.md).
#pragma once

namespace hybridloc::sim {

// argv: the options after "label-truth". Exit code: 0 written, 2 usage, 1 world, recording, walk or
// file errors.
int run_label_truth(int argc, char** argv);

}  // namespace hybridloc::sim
