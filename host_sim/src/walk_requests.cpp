// walk_requests (walk_requests.h): the plan's steps as the service's JSON-lines requests.
#include "hybridloc/sim/walk_requests.h"

#include <cmath>
#include <cstdio>

namespace hybridloc::sim {

std::string json_quote(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += esc;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string sim_place_request(const algo::Pose2& pose) {
  double theta_deg = algo::rad_to_deg(algo::wrap_angle_rad(pose.theta_rad));
  if (theta_deg <= -180.0) theta_deg += 360.0;
  char line[160];
  std::snprintf(line, sizeof line, "{\"cmd\":\"sim_place\",\"x_mm\":%.3f,\"y_mm\":%.3f,\"theta_deg\":%.4f}\n",
                pose.x_mm, pose.y_mm, theta_deg);
  return line;
}

std::string walk_requests(const World& world, const WalkPlan& plan, const std::string& record_path) {
  std::string out;
  if (!plan.steps.empty()) out += sim_place_request(plan.steps.front().pose);
  out += "{\"cmd\":\"record_start\",\"path\":" + json_quote(record_path) + "}\n";
  for (const WalkStep& step : plan.steps) {
    out += sim_place_request(step.pose);
    if (step.kind == WalkStepKind::kWaypoint) continue;
    out += "{\"cmd\":\"record_node\",\"name\":" + json_quote(world.nodes[step.node].name) + "}\n";
  }
  out += "{\"cmd\":\"record_stop\"}\n{\"cmd\":\"stop\"}\n";
  return out;
}

}  // namespace hybridloc::sim
