// A generated room's frame (generator_plan.h): interior, room frame to world, its door.
#include "generator_plan.h"

namespace hybridloc::sim::gen {

Rect interior_of(const RoomPlan& r) {
  return Rect{r.cell.x0_mm + kHalfWallMm, r.cell.y0_mm + kHalfWallMm, r.cell.x1_mm - kHalfWallMm,
              r.cell.y1_mm - kHalfWallMm};
}

double interior_width_mm(const RoomPlan& r) {
  return interior_of(r).width_mm();
}
double interior_depth_mm(const RoomPlan& r) {
  return interior_of(r).height_mm();
}

Vec2 to_world(const RoomPlan& r, double u_mm, double v_mm) {
  const Rect in = interior_of(r);
  if (r.door_wall == DoorWall::kSouth) return Vec2{in.x0_mm + u_mm, in.y0_mm + v_mm};
  return Vec2{in.x1_mm - u_mm, in.y1_mm - v_mm};
}

double yaw_to_world_deg(const RoomPlan& r, double yaw_local_deg) {
  double yaw = r.door_wall == DoorWall::kSouth ? yaw_local_deg : yaw_local_deg + 180.0;
  while (yaw > 180.0) yaw -= 360.0;
  while (yaw <= -180.0) yaw += 360.0;
  return yaw;
}

void door_in_world(const RoomPlan& r, double* x0_mm, double* x1_mm, double* line_y_mm) {
  const Vec2 a = to_world(r, r.door_u0_mm, 0.0);
  const Vec2 b = to_world(r, r.door_u1_mm, 0.0);
  *x0_mm = a.x_mm < b.x_mm ? a.x_mm : b.x_mm;
  *x1_mm = a.x_mm < b.x_mm ? b.x_mm : a.x_mm;
  *line_y_mm = r.door_wall == DoorWall::kSouth ? r.cell.y0_mm : r.cell.y1_mm;
}

}  // namespace hybridloc::sim::gen
