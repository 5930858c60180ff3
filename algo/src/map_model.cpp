#include "hybridloc/algo/map_model.h"

#include <cmath>
#include <cstring>

#include "hybridloc/base/utf8.h"

namespace hybridloc::algo {

void Map::clear() {
  nodes_.clear();
  objects_.clear();
  features_.clear();
  edges_.clear();
  grids_.clear();
  overflow_count_ = 0;
  finalized_ = false;
}

Status Map::add_node(const char* name, Span<const Point2> scan_mm, std::uint16_t* index_out) {
  Label label;
  HL_TRY(Label::make(name, &label));
  if (!is_utf8(label.text, std::strlen(label.text))) return Status::kParseError;  // labels reach the answers
  if (scan_mm.empty()) return Status::kEmptyInput;
  if (scan_mm.size() > kMaxScanPoints) {
    ++overflow_count_;
    return Status::kCapacityExceeded;
  }
  for (const Point2& p : scan_mm) {
    if (!is_finite(p)) return Status::kNonFiniteInput;
  }
  MapNode* node = nodes_.emplace_default();
  if (node == nullptr) {
    ++overflow_count_;
    return Status::kCapacityExceeded;
  }
  node->name = label;
  (void)node->scan_mm.assign(scan_mm);  // size checked above
  finalized_ = false;
  if (index_out != nullptr) *index_out = static_cast<std::uint16_t>(nodes_.size() - 1);
  return Status::kOk;
}

Status Map::add_object(std::uint16_t node, const char* label, Span<const Feature> features,
                       std::uint16_t* index_out) {
  if (node >= nodes_.size()) return Status::kOutOfRange;
  Label l;
  HL_TRY(Label::make(label, &l));
  if (!is_utf8(l.text, std::strlen(l.text))) return Status::kParseError;
  if (features.empty()) return Status::kEmptyInput;
  for (const Feature& f : features) {
    if (!is_finite(f.position_mm)) return Status::kNonFiniteInput;
    for (float v : f.descriptor.v) {
      if (!std::isfinite(v)) return Status::kNonFiniteInput;
    }
  }
  if (features.size() > kMaxFeaturesPerObject || features_.size() + features.size() > kMaxMapFeatures ||
      objects_.full() || nodes_[node].objects.full()) {
    ++overflow_count_;
    return Status::kCapacityExceeded;
  }
  MapObject o;
  o.label = l;
  o.node = node;
  o.first_feature = static_cast<std::uint16_t>(features_.size());
  o.feature_count = static_cast<std::uint16_t>(features.size());
  double sx = 0.0, sy = 0.0, sz = 0.0;
  for (const Feature& f : features) {
    (void)features_.push_back(f);  // room checked above
    sx += f.position_mm.x_mm;
    sy += f.position_mm.y_mm;
    sz += f.position_mm.z_mm;
  }
  const double n = static_cast<double>(features.size());
  o.centroid_mm = Point3{static_cast<float>(sx / n), static_cast<float>(sy / n), static_cast<float>(sz / n)};
  (void)objects_.push_back(o);
  (void)nodes_[node].objects.push_back(static_cast<std::uint16_t>(objects_.size() - 1));
  finalized_ = false;
  if (index_out != nullptr) *index_out = static_cast<std::uint16_t>(objects_.size() - 1);
  return Status::kOk;
}

Status Map::add_edge(std::uint16_t from, std::uint16_t to, const Pose2& to_in_from) {
  finalized_ = false;  // twins (finalize()) depend on the arcs
  if (from >= nodes_.size() || to >= nodes_.size() || from == to) return Status::kOutOfRange;
  if (!is_finite(to_in_from)) return Status::kNonFiniteInput;
  if (edges_.push_back(MapEdge{from, to, to_in_from}) != Status::kOk) {
    ++overflow_count_;
    return Status::kCapacityExceeded;
  }
  return Status::kOk;
}

Status Map::set_node_region(std::uint16_t node, Span<const Point2> polygon_mm) {
  if (node >= nodes_.size()) return Status::kOutOfRange;
  if (polygon_mm.size() < 3) return Status::kTooFewPoints;
  if (polygon_mm.size() > kMaxRegionVertices) {
    ++overflow_count_;
    return Status::kCapacityExceeded;
  }
  for (const Point2& p : polygon_mm) {
    if (!is_finite(p)) return Status::kNonFiniteInput;
  }
  (void)nodes_[node].region_mm.assign(polygon_mm);
  return Status::kOk;
}

Status Map::set_node_pose(std::uint16_t node, const Pose2& pose_in_map) {
  if (node >= nodes_.size()) return Status::kOutOfRange;
  if (!is_finite(pose_in_map)) return Status::kNonFiniteInput;
  nodes_[node].pose_in_map = pose_in_map;
  return Status::kOk;
}

Status Map::node_holding(std::uint16_t from, const Pose2& pose_in_from, std::uint16_t* node,
                         Pose2* pose_in_node) const {
  if (from >= nodes_.size() || node == nullptr || pose_in_node == nullptr) return Status::kOutOfRange;
  const MapNode& own = nodes_[from];
  const Point2 here{static_cast<float>(pose_in_from.x_mm), static_cast<float>(pose_in_from.y_mm)};
  if (own.region_mm.size() >= 3 && polygon_contains(own.region_mm.data(), own.region_mm.size(), here)) {
    *node = from;
    *pose_in_node = pose_in_from;
    return Status::kOk;
  }
  for (std::size_t j = 0; j < nodes_.size(); ++j) {
    const MapNode& other = nodes_[j];
    if (j == from || other.region_mm.size() < 3) continue;
    Pose2 from_in_j;
    if (relative_pose(static_cast<std::uint16_t>(j), from, &from_in_j) != Status::kOk) continue;
    const Pose2 p = compose(from_in_j, pose_in_from);
    const Point2 q{static_cast<float>(p.x_mm), static_cast<float>(p.y_mm)};
    if (polygon_contains(other.region_mm.data(), other.region_mm.size(), q)) {
      *node = static_cast<std::uint16_t>(j);
      *pose_in_node = p;
      return Status::kOk;
    }
  }
  return Status::kNoCandidates;
}

Status Map::finalize() {
  finalized_ = false;
  if (nodes_.empty()) return Status::kNoNodes;
  grids_.clear();
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    HL_TRY(grids_.build(static_cast<std::uint16_t>(i), nodes_[i].scan_mm.span()));
  }
  for (std::size_t i = 0; i < objects_.size(); ++i) {
    twin_[i] = -1;
    const MapObject& a = objects_[i];
    for (std::size_t j = 0; j < objects_.size() && twin_[i] < 0; ++j) {
      const MapObject& b = objects_[j];
      if (j == i || !elsewhere(a, b)) continue;
      if (std::strcmp(a.label.text, b.label.text) == 0 || look_alike_fraction(a, b) >= kTwinMatchFraction) {
        twin_[i] = static_cast<std::int16_t>(j);
      }
    }
  }
  finalized_ = true;
  return Status::kOk;
}

bool Map::elsewhere(const MapObject& a, const MapObject& b) const {
  Pose2 b_in_a;
  if (relative_pose(a.node, b.node, &b_in_a) != Status::kOk) return true;  // nothing says it is the same
  const double c = std::cos(b_in_a.theta_rad), s = std::sin(b_in_a.theta_rad);
  const double x = b_in_a.x_mm + c * b.centroid_mm.x_mm - s * b.centroid_mm.y_mm;
  const double y = b_in_a.y_mm + s * b.centroid_mm.x_mm + c * b.centroid_mm.y_mm;
  return std::hypot(x - a.centroid_mm.x_mm, y - a.centroid_mm.y_mm) > kTwinSeparationMm;
}

float Map::look_alike_fraction(const MapObject& a, const MapObject& b) const {
  if (a.feature_count == 0 || b.feature_count == 0) return 0.0f;
  const std::size_t na = a.feature_count < kTwinProbeFeatures ? a.feature_count : kTwinProbeFeatures;
  const float gate2 = kTwinDescriptorDistance * kTwinDescriptorDistance;
  const float ratio2 = kTwinRatioTest * kTwinRatioTest;
  std::size_t close = 0;
  for (std::size_t i = 0; i < na; ++i) {
    const Descriptor& da = features_[a.first_feature + i * a.feature_count / na].descriptor;
    float best = 1e30f, second = 1e30f;
    for (std::size_t j = 0; j < b.feature_count; ++j) {
      const float d = squared_distance(da, features_[b.first_feature + j].descriptor);
      if (d < best) {
        second = best;
        best = d;
      } else if (d < second) {
        second = d;
      }
    }
    // As recognition matches: close, and clearly closer than the next (b's features all count).
    if (best < gate2 && best < ratio2 * second) ++close;
  }
  return static_cast<float>(close) / static_cast<float>(na);
}

Status Map::relative_pose(std::uint16_t from, std::uint16_t to, Pose2* to_in_from) const {
  if (from >= nodes_.size() || to >= nodes_.size() || to_in_from == nullptr) return Status::kOutOfRange;
  // Breadth-first search over the arcs, composing poses along the way.
  Pose2 pose_in_from[kMaxNodes];
  bool seen[kMaxNodes] = {};
  std::uint16_t queue[kMaxNodes];
  std::size_t head = 0, tail = 0;
  pose_in_from[from] = Pose2{};
  seen[from] = true;
  queue[tail++] = from;
  while (head < tail) {
    const std::uint16_t n = queue[head++];
    if (n == to) {
      *to_in_from = pose_in_from[n];
      return Status::kOk;
    }
    for (const MapEdge& e : edges_) {
      std::uint16_t next = 0;
      Pose2 step;
      if (e.from == n) {
        next = e.to;
        step = e.to_in_from;
      } else if (e.to == n) {
        next = e.from;
        step = inverse(e.to_in_from);
      } else {
        continue;
      }
      if (seen[next]) continue;
      seen[next] = true;
      pose_in_from[next] = compose(pose_in_from[n], step);
      queue[tail++] = next;
    }
  }
  return Status::kNoCandidates;
}

}  // namespace hybridloc::algo
