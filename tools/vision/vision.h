// hybridloc-vision: the whole tool behind one call (main.cpp is a thin wrapper; the tests in
// tests/host_sim call it and run the binary). Commands:
//   match A B [--homography H.xml] --json OUT      keypoints, ratio-test matches, correct matches under H
//   find --object OBJ --scene SCENE --json OUT     RANSAC homography, inliers, the object's outline
//   stereo --left L --right R [--gt GT] --json OUT keypoint disparities, GT agreement
// Options, JSON fields and exit codes: docs/vision-tool.md.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace hybridloc::vision {

// Exit codes.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // bad input file, nothing found, output not written
inline constexpr int kExitUsage = 2;    // bad command line

// args without the program name. Messages for the user go to out (summary) and err (errors).
int run_vision(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace hybridloc::vision
