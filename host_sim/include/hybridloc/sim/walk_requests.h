// The mapper's walk (mapper_walk.h) as the JSON-lines requests a mapper sends the firmware's service
// (docs/firmware.md): `sim_place` at the first node point, `record_start`, then along the plan a
// `sim_place` at every step and, at node points and stations, `record_node` with the node's name (a
// station repeats its node's name: the service counts it as that node's next station), finally
// `record_stop` and `stop`. Written by `hybridloc-sim walk`. Host code.
#pragma once

#include <string>

#include "hybridloc/sim/mapper_walk.h"
#include "hybridloc/sim/world.h"

namespace hybridloc::sim {

// A string as a JSON string literal (quotes, backslashes and control characters escaped).
std::string json_quote(const std::string& s);

// One `sim_place` request: {"cmd":"sim_place","x_mm":..,"y_mm":..,"theta_deg":..} (theta in
// (-180, 180], mm to 0.001 and degrees to 0.0001: the robot stands where the plan says).
std::string sim_place_request(const algo::Pose2& pose);

// The whole walk, one request a line (each ends with '\n'); record_path: record_start's "path".
std::string walk_requests(const World& world, const WalkPlan& plan, const std::string& record_path);

}  // namespace hybridloc::sim
