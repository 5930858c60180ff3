#include "sim_pan_tilt.h"

namespace hybridloc::firmware {

std::unique_ptr<sim::SimCanBus> wire_sim_pan_tilt(hal::SocketCanBus& bus, std::uint64_t now_us,
                                                  SimPanTiltError* error) {
  *error = SimPanTiltError::kNone;
  int fds[2] = {-1, -1};
  if (!sim::make_can_socketpair(fds)) {
    *error = SimPanTiltError::kSocketpair;
    return nullptr;
  }
  auto drives = std::make_unique<sim::SimCanBus>(fds[1]);  // owns and closes the simulator's end
  if (bus.adopt(fds[0]) != Status::kOk) {
    *error = SimPanTiltError::kAdopt;
    return nullptr;
  }
  sim::SimCia402Config pan, tilt;
  pan.node = kSimPanNode;
  tilt.node = kSimTiltNode;
  drives->add_drive(pan);
  drives->add_drive(tilt);
  drives->power_on(now_us);
  return drives;
}

}  // namespace hybridloc::firmware
