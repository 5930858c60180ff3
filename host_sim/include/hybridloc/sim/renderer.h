// The rendered camera: a software z-buffer renderer of a World into rectified 8-bit gray stereo
// images, with an object-id image. Surfaces are textured parallelograms and triangles: obstacle
// sides and tops, floor and ceiling (procedural noise, mild), objects (box faces and a panel's
// front face painted with the object's picture, see textures.h) and people (octagonal prisms).
// Texture sampling is trilinear over mip levels. Camera geometry is the feature-level camera's
// (camera_sim.cpp): centre at the robot's (x, y) at CameraSpec::height_mm, pan direction k at
// 2*pi*k/directions from the robot's +x, camera x right, y down, z forward; the left eye is the
// reference, the right eye baseline_mm to its right with parallel axes (a rectified pair:
// disparity = focal_px * baseline_mm / z). Intrinsics, image size and gray noise come from
// CameraSpec. Called by the rendered observation, the map builder, the experiments and tests.
// Host code.
#pragma once

#include <cstdint>
#include <vector>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/sim/textures.h"
#include "hybridloc/sim/world.h"

namespace hybridloc::sim {

enum class Eye : std::uint8_t { kLeft, kRight };

// A camera in the world: optical centre and axes (x right, y down, z forward), world frame.
struct CameraPose {
  double origin_mm[3] = {0, 0, 0};
  double right[3] = {0, -1, 0};
  double down[3] = {0, 0, -1};
  double forward[3] = {1, 0, 0};
};

// The pose of one eye of the camera on a robot at robot_in_world, pan direction `direction`.
CameraPose camera_pose(const CameraSpec& camera, const algo::Pose2& robot_in_world, int direction, Eye eye);

// One rendered image; pixel (x, y) at index y * width_px + x, its centre at image coordinates (x, y).
struct RenderedView {
  int width_px = 0;
  int height_px = 0;
  std::vector<std::uint8_t> gray;     // gray 100 (plus noise) where no surface is
  std::vector<std::int16_t> object;   // index into World::objects shown by the pixel, -1 none
  std::vector<float> depth_mm;        // camera z of the surface shown, 0 where nothing is
  std::vector<std::int32_t> surface;  // the renderer's surface index, -1 none (internal, for tests)

  std::uint8_t gray_at(int x_px, int y_px) const { return gray[index(x_px, y_px)]; }
  int object_at(int x_px, int y_px) const { return object[index(x_px, y_px)]; }
  float depth_at(int x_px, int y_px) const { return depth_mm[index(x_px, y_px)]; }

 private:
  std::size_t index(int x_px, int y_px) const {
    return static_cast<std::size_t>(y_px) * static_cast<std::size_t>(width_px) +
           static_cast<std::size_t>(x_px);
  }
};

struct RenderOptions {
  bool mipmap = true;      // false: bilinear sampling of level 0 only (aliases when far)
  bool noise = true;       // false: no gray noise (CameraSpec::gray_noise_sigma ignored)
  std::uint64_t seed = 1;  // gray noise stream
};

class Renderer {
 public:
  // Builds the surfaces of `world` (present objects only) once. `textures` holds the objects'
  // pictures (load_textures) and must outlive the renderer; objects without one get a
  // procedural pattern from their appearance seed.
  Renderer(const World& world, const TextureSet& textures);

  const World& world() const { return world_; }
  std::size_t surface_count() const { return surfaces_.size(); }

  // Renders one image seen from `pose` with the world's camera intrinsics into *out (resized).
  void render(const CameraPose& pose, const RenderOptions& options, RenderedView* out) const;
  // One eye of the robot's camera in pan direction `direction`.
  void render_eye(const algo::Pose2& robot_in_world, int direction, Eye eye, const RenderOptions& options,
                  RenderedView* out) const;

 private:
  struct Surface {
    double p0[3];        // corner at surface coordinates (s, t) = (0, 0), world frame
    double e1[3];        // edge to (1, 0)
    double e2[3];        // edge to (0, 1)
    double normal[3];    // outward unit normal: seen only from this side
    bool triangle;       // s + t <= 1 instead of the whole parallelogram
    int texture;         // index into texture_table_
    float u0, u_s, u_t;  // level-0 texel coordinates: u = u0 + s * u_s + t * u_t
    float v0, v_s, v_t;  //                             v = v0 + s * v_s + t * v_t
    float gain, bias;    // gray = (bias + gain * texel) * light
    float light;
    std::int16_t object;  // index into World::objects, -1 none
  };
  // A face in local coordinates of a frame (origin, x and y axes in the world, z up).
  struct Frame {
    double origin[3];
    double c, s;  // cos and sin of the yaw
  };
  void add_obstacle(const Obstacle& o, std::uint32_t seed, float base_gray, std::int16_t object);
  void add_person(const PersonSpec& p, std::uint32_t seed);
  void add_object(const ObjectSpec& o, std::int16_t index, int texture);
  void add_face(const Frame& f, const double p0[3], const double e1[3], const double e2[3], int texture,
                const float uv[6], float gain, float bias, std::int16_t object);
  void add_surface(Surface s);

  World world_;
  MipTexture surface_noise_;                      // walls, furniture, floor, ceiling, people
  std::vector<MipTexture> object_patterns_;       // objects without a picture
  std::vector<const MipTexture*> texture_table_;  // [0] surface noise, then pictures, then patterns
  std::vector<Surface> surfaces_;
};

}  // namespace hybridloc::sim
