// The simulated world: a floor plan in millimetres (walls and furniture as
// polygons), the objects the camera recognizes, the map's node points with the
// region each covers, people, and the sensor parameters. Host code: the
// standard library is allowed here.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hybridloc/algo/geometry.h"

namespace hybridloc::sim {

struct Vec2 {
  double x_mm = 0.0;
  double y_mm = 0.0;
};

// A simple closed polygon (first vertex not repeated), world frame.
struct Polygon {
  std::vector<Vec2> vertices_mm;
  bool contains(const Vec2& p) const;  // even-odd rule
};

// A solid prism from the floor up to height_mm: walls, furniture.
struct Obstacle {
  std::string name;
  Polygon shape;
  double height_mm = 2500.0;
};

enum class ObjectKind : std::uint8_t {
  kBox,    // features on the four sides and the top
  kPanel,  // features on the front face only (the object's +x side): pictures, posters, screens
};

// An object the camera can recognize. Its frame: origin at the centre of its
// footprint at height base_z_mm, x forward (front face), y left, z up.
struct ObjectSpec {
  std::string label;  // "A".."N"; two objects may share a label only if they share appearance
  ObjectKind kind = ObjectKind::kBox;
  double x_mm = 0.0, y_mm = 0.0, base_z_mm = 0.0, yaw_rad = 0.0;
  double width_mm = 400.0;   // along the object's y
  double depth_mm = 400.0;   // along the object's x
  double height_mm = 400.0;  // along z
  int feature_count = 60;
  std::uint32_t appearance_seed = 1;  // same seed: same descriptors and same feature layout
  bool present = true;                // false: removed from the scene (experiment 2)
  // Picture painted on the object by the rendered camera: a file name resolved against the
  // textures directory (docs/world-format.md); empty: a procedural pattern from appearance_seed.
  std::string texture;
  int source_line = 0;  // line of its record in the world file (0: built in code); for messages
};

struct NodeSpec {
  std::string name;
  algo::Pose2 pose;  // the node frame in the world: where the robot stood while mapping
  Polygon region;    // the part of the world this node stands for
};

struct PersonSpec {
  double x_mm = 0.0, y_mm = 0.0;
  double radius_mm = 200.0;
  double height_mm = 1750.0;
};

// One 180° laser on the robot.
struct LaserSpec {
  algo::Pose2 mount;  // laser frame in the robot frame
  double height_mm = 300.0;
  double fov_deg = 180.0;
  double step_deg = 0.5;
  double max_range_mm = 8000.0;
  double noise_sigma_mm = 10.0;
  double spurious_rate = 0.01;  // fraction of beams returning a uniform random range
};

struct CameraSpec {
  int directions = 8;  // pan directions, 360/directions apart, direction 0 = robot +x
  double hfov_deg = 60.0;
  double vfov_deg = 45.0;
  double height_mm = 1200.0;  // optical centre above the floor
  double max_range_mm = 6000.0;
  double max_incidence_deg = 70.0;  // features seen at most this far from their surface normal
  double detection_probability = 0.8;
  double descriptor_noise = 0.05;  // sigma per component before re-normalizing
  double focal_px = 500.0;
  double baseline_mm = 120.0;
  double disparity_noise_px = 0.3;
  double pixel_noise_px = 0.3;  // image-plane noise of the keypoint
  double clutter_per_m = 4.0;   // clutter features per metre of wall (fixed in the world)
  // The rendered camera (renderer.h): image size, principal point (pixel centres at integer
  // coordinates, origin top-left) and Gaussian gray-level noise added to every pixel.
  int image_width_px = 640;
  int image_height_px = 480;
  double cx_px = 319.5;  // default: the image centre, (width - 1) / 2
  double cy_px = 239.5;
  double gray_noise_sigma = 2.0;  // gray levels (0-255 scale)
};

struct World {
  std::string name;
  double width_mm = 10000.0;  // bounds: [0, width] x [0, height]
  double height_mm = 5000.0;
  std::vector<Obstacle> obstacles;
  std::vector<ObjectSpec> objects;
  std::vector<NodeSpec> nodes;
  std::vector<PersonSpec> people;
  std::vector<LaserSpec> lasers;  // the built-in robot has two: front and back
  CameraSpec camera;
  std::uint32_t clutter_seed = 7;
  // Where object textures are looked up (`textures` record); empty: the default directory.
  // Relative to the world file's directory.
  std::string textures_dir;
  std::string source_name;  // the file it was read from (parse_world's source_name); for messages
};

// The built-in world "home", modelled on the paper: 10 m x 5 m, 5 nodes,
// 14 objects A-N, two places whose layouts alone are alike.
World builtin_home();

// Reads a world file (format in docs/world-format.md). On failure returns false
// and sets *error to "FILE:LINE: what is wrong".
bool load_world(const std::string& path, World* out, std::string* error);
bool parse_world(const std::string& text, const std::string& source_name, World* out, std::string* error);
// Writes a world in the same format (load_world(format_world(w)) == w).
std::string format_world(const World& w);

}  // namespace hybridloc::sim
