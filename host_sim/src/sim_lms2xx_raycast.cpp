// simulator_range_source: LMS2xx ranges by ray casting in a Simulator's world.
#include <cmath>
#include <memory>

#include "hybridloc/algo/rng.h"
#include "hybridloc/sim/sim_lms2xx.h"
#include "hybridloc/sim/simulator.h"

namespace hybridloc::sim {

namespace {

constexpr double kFovDeg = 180.0;
constexpr double kMaxRangeMm = 8000.0;
constexpr std::uint32_t kNoReturnMm = 9000;  // above the 8182 mm limit: encoded as "beyond range"

}  // namespace

LmsRangeSource simulator_range_source(const Simulator& simulator, const algo::Pose2& robot_in_world,
                                      const algo::Pose2& mount) {
  return simulator_range_source(
      simulator, [robot_in_world]() { return robot_in_world; }, mount);
}

LmsRangeSource simulator_range_source(const Simulator& simulator, std::function<algo::Pose2()> robot_in_world,
                                      const algo::Pose2& mount) {
  World world = simulator.world();
  const LaserSpec base = world.lasers.empty() ? LaserSpec() : world.lasers.front();
  auto state = std::make_shared<std::unique_ptr<Simulator>>();
  auto beams = std::make_shared<std::size_t>(0);
  return [world, base, state, beams, robot_in_world, mount](std::uint64_t,
                                                            std::vector<std::uint32_t>& ranges_mm) {
    const std::size_t n = ranges_mm.size();
    if (n < 2) return;
    const double step_deg = kFovDeg / static_cast<double>(n - 1);
    if (!*state || *beams != n) {  // one noise-free laser at the mount, built for this beam count
      World w = world;
      LaserSpec l = base;
      l.mount = mount;
      l.fov_deg = kFovDeg;
      l.step_deg = step_deg;
      l.max_range_mm = kMaxRangeMm;
      l.noise_sigma_mm = 0.0;
      l.spurious_rate = 0.0;
      w.lasers.assign(1, l);
      *state = std::make_unique<Simulator>(std::move(w));
      *beams = n;
    }
    for (std::uint32_t& r : ranges_mm) r = kNoReturnMm;
    algo::Rng rng(1);
    const algo::Pose2 laser_from_robot = algo::inverse(mount);
    for (const algo::Point2& p : (*state)->scan(robot_in_world(), rng)) {
      const algo::Point2 q = algo::transform(laser_from_robot, p);  // laser frame
      const double a_deg = std::atan2(q.y_mm, q.x_mm) * 180.0 / 3.14159265358979323846;
      const long beam = std::lround((a_deg + 0.5 * kFovDeg) / step_deg);
      if (beam < 0 || beam >= static_cast<long>(n)) continue;
      const double range = std::hypot(static_cast<double>(q.x_mm), static_cast<double>(q.y_mm));
      ranges_mm[static_cast<std::size_t>(beam)] = static_cast<std::uint32_t>(std::lround(range));
    }
  };
}

}  // namespace hybridloc::sim
