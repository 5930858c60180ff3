// The generated world's object models (generator_plan.h): one appearance per label.
#include <cmath>
#include <string>
#include <utility>

#include "generator_plan.h"

namespace hybridloc::sim::gen {
namespace {

// The pictures of the shared textures folder (../shared/data/textures, as the home uses).
const char* const kPictures[] = {
    "HappyFish.jpg",    "LinuxLogo.jpg", "WindowsLogo.jpg", "apple.jpg",    "basketball1.png",
    "blox.jpg",         "board.jpg",     "butterfly.jpg",   "cards.png",    "chicky_512.png",
    "ela_original.jpg", "fruits.jpg",    "home.jpg",        "messi5.jpg",   "notes.png",
    "orange.jpg",       "pic2.png",      "pic4.png",        "smarties.png", "squirrel_cls.jpg",
    "stuff.jpg",        "sudoku.png",
};

}  // namespace

Catalog::Catalog(algo::Rng& rng) : rng_(rng) {
  for (const char* p : kPictures) pictures_.emplace_back(p);
  for (std::size_t i = pictures_.size(); i > 1; --i) {  // Fisher-Yates with the project's Rng
    std::swap(pictures_[i - 1], pictures_[rng_.below(static_cast<std::uint32_t>(i))]);
  }
}

ObjectSpec Catalog::place(const RoomPlan& room, const LocalObject& o) {
  auto it = looks_.find(o.label);
  if (it == looks_.end()) {
    Look look{o.kind, o.width_mm, o.depth_mm, o.height_mm, 0, 0, ""};
    look.features = 55 + static_cast<int>(rng_.below(36));  // 55-90, as in the home
    look.seed = 1000u + static_cast<std::uint32_t>(looks_.size()) * 7919u + rng_.below(7919u);
    if (!pictures_.empty()) {
      look.texture = pictures_.back();
      pictures_.pop_back();
    }
    it = looks_.emplace(o.label, look).first;
  }
  const Look& look = it->second;
  const Vec2 p = to_world(room, o.u_mm, o.v_mm);
  ObjectSpec s;
  s.label = o.label;
  s.kind = look.kind;
  s.x_mm = p.x_mm;
  s.y_mm = p.y_mm;
  s.base_z_mm = o.base_z_mm;
  s.yaw_rad = algo::deg_to_rad(yaw_to_world_deg(room, o.yaw_deg));
  s.width_mm = look.width_mm;
  s.depth_mm = look.depth_mm;
  s.height_mm = look.height_mm;
  s.feature_count = look.features;
  s.appearance_seed = look.seed;
  s.texture = look.texture;
  return s;
}

}  // namespace hybridloc::sim::gen
