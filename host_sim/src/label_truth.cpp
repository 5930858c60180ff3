// label_truth (label_truth.h): the recording's views placed on the walk's plan, their object-id images
// rendered and each object's visible parts outlined.
#include "hybridloc/sim/label_truth.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace hybridloc::sim {
namespace {

// The camera's axes in the robot frame (forward, right, down; x forward, y left, z up) at pan and tilt.
void view_axes(double pan_rad, double tilt_rad, double fwd[3], double right[3], double down[3]) {
  const double c = std::cos(pan_rad), s = std::sin(pan_rad);
  const double ct = std::cos(tilt_rad), st = std::sin(tilt_rad);
  fwd[0] = c * ct, fwd[1] = s * ct, fwd[2] = st;
  right[0] = s, right[1] = -c, right[2] = 0.0;
  down[0] = c * st, down[1] = s * st, down[2] = -ct;
}

// The outlines of the labelled objects one rendered view shows (own_region: only the objects standing
// in it, a station's rule).
void outline_view(const World& world, const RenderedView& image, const Polygon* own_region,
                  const OutlineOptions& options, mapping::LabelView* out, LabelTruthReport* report) {
  std::vector<std::size_t> pixels(world.objects.size(), 0);
  for (const std::int16_t o : image.object) {
    if (o >= 0 && static_cast<std::size_t>(o) < pixels.size()) ++pixels[static_cast<std::size_t>(o)];
  }
  std::vector<std::uint8_t> mask(image.object.size());
  for (std::size_t o = 0; o < world.objects.size(); ++o) {
    const ObjectSpec& spec = world.objects[o];
    if (pixels[o] == 0 || spec.label.empty()) continue;
    if (own_region != nullptr && !own_region->contains(Vec2{spec.x_mm, spec.y_mm})) continue;
    for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = image.object[i] == static_cast<int>(o) ? 1 : 0;
    for (const PixelPolygon& p :
         outline_mask(mask, image.width_px, image.height_px, options, &report->outlines)) {
      mapping::LabelObject lo;
      lo.label = spec.label;
      for (const PixelPoint& q : p) lo.polygon_px.push_back(mapping::LabelPixel{q.x_px, q.y_px});
      out->objects.push_back(std::move(lo));
      ++report->polygons;
    }
  }
}

}  // namespace

std::vector<TruthView> plan_views(const World& world, const WalkPlan& plan) {
  std::vector<TruthView> out;
  const int directions = std::max(1, world.camera.directions);
  for (std::size_t n = 0; n < world.nodes.size(); ++n) {
    std::size_t flat = 0;
    for (const WalkStep& step : plan.steps) {
      if (step.kind == WalkStepKind::kWaypoint || step.node != n) continue;
      for (int k = 0; k < directions; ++k)
        out.push_back(TruthView{n, flat++, step.station, 2.0 * algo::kPi * k / directions, 0.0});
    }
  }
  return out;
}

bool recording_views(const World& world, const mapping::Recording& rec, std::vector<TruthView>* out,
                     std::string* error) {
  out->clear();
  for (const mapping::RecordedNode& rn : rec.nodes) {
    std::size_t node = world.nodes.size();
    for (std::size_t n = 0; n < world.nodes.size(); ++n) node = world.nodes[n].name == rn.name ? n : node;
    if (node == world.nodes.size()) {
      *error = "the recording's node '" + rn.name + "' is not in world '" + world.name + "'";
      return false;
    }
    std::vector<std::size_t> station_scans;  // a text recording says a station by its scan
    for (std::size_t v = 0; v < rn.views.size(); ++v) {
      const mapping::RecordedView& rv = rn.views[v];
      std::uint32_t station = rv.station;
      if (station == 0 && rv.scan != mapping::RecordedView::kAtNodePoint) {
        auto it = std::find(station_scans.begin(), station_scans.end(), rv.scan);
        if (it == station_scans.end()) it = station_scans.insert(station_scans.end(), rv.scan);
        station = static_cast<std::uint32_t>(it - station_scans.begin()) + 1;
      }
      out->push_back(TruthView{node, v, station, rv.pan_rad, rv.tilt_rad});
    }
  }
  return true;
}

int sim_direction(const CameraSpec& camera, double pan_rad) {
  const int directions = std::max(1, camera.directions);
  long k = std::lround(pan_rad / (2.0 * algo::kPi / directions)) % directions;
  return static_cast<int>(k < 0 ? k + directions : k);
}

bool project_to_view(const CameraSpec& camera, double pan_rad, double tilt_rad, const algo::Point3& robot_mm,
                     double* u_px, double* v_px) {
  double fwd[3], right[3], down[3];
  view_axes(pan_rad, tilt_rad, fwd, right, down);
  const double q[3] = {robot_mm.x_mm, robot_mm.y_mm, robot_mm.z_mm - camera.height_mm};
  const double z = q[0] * fwd[0] + q[1] * fwd[1] + q[2] * fwd[2];
  if (!(z > 1.0)) return false;
  *u_px = camera.cx_px + camera.focal_px * (q[0] * right[0] + q[1] * right[1] + q[2] * right[2]) / z;
  *v_px = camera.cy_px + camera.focal_px * (q[0] * down[0] + q[1] * down[1] + q[2] * down[2]) / z;
  return true;
}

bool label_truth(const Simulator& sim, const Renderer& renderer, const WalkPlan& plan,
                 const std::vector<TruthView>& views, const OutlineOptions& options, mapping::Labels* out,
                 LabelTruthReport* report, std::string* error) {
  const World& world = sim.world();
  LabelTruthReport local;
  LabelTruthReport& rep = report != nullptr ? *report : local;
  rep = LabelTruthReport{};
  *out = mapping::Labels{};
  out->has_origin = !world.nodes.empty();
  if (out->has_origin) out->origin = world.nodes[0].pose;
  std::map<std::size_t, std::size_t> node_entry;  // world node -> index into out->nodes
  RenderOptions render;
  render.noise = false;
  RenderedView image;
  for (const TruthView& tv : views) {
    const WalkStep* step = tv.node < world.nodes.size() ? find_sweep(plan, tv.node, tv.station) : nullptr;
    if (step == nullptr) {
      *error = "view " + std::to_string(tv.view) + " of node " + std::to_string(tv.node) + ": station " +
               std::to_string(tv.station) + " is not on the walk";
      return false;
    }
    const NodeSpec& node = world.nodes[tv.node];
    auto [it, added] = node_entry.emplace(tv.node, out->nodes.size());
    if (added) {
      mapping::LabelNode ln;
      ln.name = node.name;
      if (node.region.vertices_mm.size() >= 3) {
        for (const Vec2& v : node.region.vertices_mm)
          ln.region_mm.push_back(algo::Point2{static_cast<float>(v.x_mm), static_cast<float>(v.y_mm)});
      }
      out->nodes.push_back(std::move(ln));
    }
    renderer.render_eye(step->pose, sim_direction(world.camera, tv.pan_rad), Eye::kLeft, render, &image);
    mapping::LabelView lv;
    lv.view = tv.view;
    outline_view(world, image, tv.station > 0 ? &node.region : nullptr, options, &lv, &rep);
    ++rep.views;
    out->nodes[it->second].views.push_back(std::move(lv));  // also when it shows no object: looked at
  }
  return true;
}

}  // namespace hybridloc::sim
