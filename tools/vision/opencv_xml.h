// Reads one 3 x 3 double matrix from an OpenCV FileStorage XML file (the ground-truth homography
// H1to3p.xml, node H13), for `hybridloc-vision match --homography`. Only what such files hold:
// <NODE type_id="opencv-matrix"><rows>3</rows><cols>3</cols><dt>d</dt><data>9 numbers</data></NODE>.
#pragma once

#include <array>
#include <string>

namespace hybridloc::vision {

using Matrix3 = std::array<double, 9>;  // row-major

// Parses text; node empty = the first opencv-matrix node. False with *error on any mismatch.
bool parse_opencv_matrix3(const std::string& text, const std::string& node, Matrix3* out, std::string* error);
// Reads the file at path (errors prefixed with the path).
bool read_opencv_matrix3(const std::string& path, const std::string& node, Matrix3* out, std::string* error);

}  // namespace hybridloc::vision
