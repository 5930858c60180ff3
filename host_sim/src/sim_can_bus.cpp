// SimCanBus: the simulated drives' side of the socketpair that stands in for a CAN bus.
#include <errno.h>
#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include "hybridloc/hal/can_error.h"
#include "hybridloc/sim/sim_cia402_drive.h"

namespace hybridloc::sim {

bool make_can_socketpair(int fds[2]) {
  return ::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, fds) == 0;
}

SimCanBus::SimCanBus(int fd) : fd_(fd) {
  const int flags = ::fcntl(fd_, F_GETFL, 0);
  if (flags >= 0) ::fcntl(fd_, F_SETFL, flags | O_NONBLOCK);
}

SimCanBus::~SimCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

SimCia402Drive& SimCanBus::add_drive(const SimCia402Config& config) {
  drives_.push_back(std::make_unique<SimCia402Drive>(config));
  return *drives_.back();
}

SimCia402Drive* SimCanBus::drive(std::uint8_t node) {
  for (auto& d : drives_) {
    if (d->node() == node) return d.get();
  }
  return nullptr;
}

void SimCanBus::power_on(std::uint64_t now_us) {
  for (auto& d : drives_) d->power_on(now_us);
}

void SimCanBus::write_frame(const hal::CanFrame& frame) {
  if (fd_ < 0) {
    ++counters_.write_failures;
    return;
  }
  std::uint8_t rec[hal::kCanRecordBytes];
  if (hal::encode_can_record(frame, rec) != Status::kOk) return;
  const ssize_t n = ::send(fd_, rec, sizeof rec, MSG_NOSIGNAL);
  if (n == static_cast<ssize_t>(sizeof rec)) {
    ++counters_.records_out;
  } else {
    ++counters_.write_failures;
  }
}

void SimCanBus::inject_error_frame(std::uint32_t class_bits, std::uint8_t controller) {
  hal::CanFrame f;
  f.error = true;
  f.id = class_bits;
  f.dlc = 8;
  f.data[1] = controller;
  write_frame(f);
}

void SimCanBus::inject_bus_off(std::uint64_t now_us, std::uint64_t restart_after_us) {
  inject_error_frame(hal::kCanErrClassBusOff);
  bus_off_ = true;
  restart_at_us_ = now_us + restart_after_us;
}

void SimCanBus::cut_cable() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void SimCanBus::step(std::uint64_t now_us) {
  std::uint8_t buf[2 * hal::kCanRecordBytes];
  for (int guard = 0; guard < 10000; ++guard) {
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // empty (EAGAIN) or the master went away
    ++counters_.records_in;
    if (n != static_cast<ssize_t>(hal::kCanRecordBytes)) {
      ++counters_.bad_records;
      continue;
    }
    const Result<hal::CanFrame> f =
        hal::decode_can_record(Span<const std::uint8_t>(buf, hal::kCanRecordBytes));
    if (!f.ok()) {
      ++counters_.bad_records;
      continue;
    }
    if (disconnected_ || bus_off_) continue;
    for (auto& d : drives_) d->on_frame(f.value(), now_us);
  }
  for (auto& d : drives_) d->step(now_us);
  hal::CanFrame out;
  for (auto& d : drives_) {
    while (d->take_frame(out)) {
      if (!disconnected_ && !bus_off_) write_frame(out);
    }
  }
  if (bus_off_ && now_us >= restart_at_us_) {
    bus_off_ = false;
    inject_error_frame(hal::kCanErrClassRestarted);
  }
}

}  // namespace hybridloc::sim
