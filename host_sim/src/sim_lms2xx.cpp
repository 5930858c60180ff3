// The simulated LMS2xx device: pty plumbing, the device thread and the request handling.
#include "hybridloc/sim/sim_lms2xx.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <cstdio>

#include "hybridloc/hal/lms2xx.h"
#include "hybridloc/hal/lms2xx_scan.h"

namespace hybridloc::sim {

namespace lms = hal::lms2xx;

namespace {

constexpr int kPollTimeoutMs = 1;
constexpr std::size_t kReadChunkBytes = 4096;
constexpr std::size_t kGarbageNoiseBytes = 24;
constexpr std::size_t kOutputReserveBytes = 64 * 1024;
constexpr std::size_t kIntactIndexCapacity = 100000;  // intact_indices stops growing here

std::uint64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000u + static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
}

std::uint32_t baud_of(speed_t speed) {
  switch (speed) {
    case B9600:
      return 9600;
    case B19200:
      return 19200;
    case B38400:
      return 38400;
    case B500000:
      return 500000;
    default:
      break;
  }
  return 0;
}

void default_ranges(std::uint64_t scan_index, std::vector<std::uint32_t>& ranges_mm) {
  for (std::size_t i = 0; i < ranges_mm.size(); ++i) {
    ranges_mm[i] = static_cast<std::uint32_t>(1000 + 10 * i + scan_index % 1000);
  }
}

}  // namespace

SimLms2xx::SimLms2xx(SimLms2xxConfig config) : config_(std::move(config)) {
  if (!config_.ranges) config_.ranges = default_ranges;
  // Everything the device thread needs is allocated here: it never allocates while streaming (the
  // test's heap guard and CppUTest's leak detector are not thread-safe).
  out_.reserve(kOutputReserveBytes);
  stats_.intact_indices.reserve(kIntactIndexCapacity);
  ranges_.reserve(hal::kLmsMaxScanValues);
  words_.reserve(hal::kLmsMaxScanValues);
  power_up();
}

SimLms2xx::~SimLms2xx() {
  stop();
  close_pty();
}

void SimLms2xx::power_up() {
  stats_.baud = 9600;
  stats_.streaming = false;
  stats_.angle_deg = 180;
  stats_.resolution_cdeg = 50;
  parser_.reset();
  out_.clear();
}

Status SimLms2xx::start() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (running_) return Status::kOk;
  if (master_fd_ < 0) HL_TRY(open_pty());
  running_ = true;
  thread_ = std::thread([this] { run(); });
  return Status::kOk;
}

void SimLms2xx::stop() {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!running_) return;
    command_ = Command::kStop;
    done_.wait(lock, [this] { return command_ == Command::kNone; });
    running_ = false;
  }
  thread_.join();
}

Status SimLms2xx::open_pty() {
  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0) return Status::kIoError;
  char name[128] = {};
  if (grantpt(master) != 0 || unlockpt(master) != 0 || ptsname_r(master, name, sizeof(name)) != 0) {
    ::close(master);
    return Status::kIoError;
  }
  fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
  fcntl(master, F_SETFD, FD_CLOEXEC);
  const int holder = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (holder < 0) {
    ::close(master);
    return Status::kIoError;
  }
  // Raw from the start, so nothing is echoed or translated before the driver configures the line.
  termios tio{};
  tcgetattr(holder, &tio);
  cfmakeraw(&tio);
  cfsetispeed(&tio, B9600);
  cfsetospeed(&tio, B9600);
  tcsetattr(holder, TCSANOW, &tio);
  master_fd_ = master;
  holder_fd_ = holder;
  slave_path_ = name;
  if (!config_.link_path.empty()) {
    const std::string tmp = config_.link_path + ".new";
    ::unlink(tmp.c_str());
    if (::symlink(name, tmp.c_str()) != 0 || ::rename(tmp.c_str(), config_.link_path.c_str()) != 0) {
      close_pty();
      return Status::kIoError;
    }
  }
  stats_.connected = true;
  return Status::kOk;
}

void SimLms2xx::close_pty() {
  if (master_fd_ >= 0) ::close(master_fd_);
  if (holder_fd_ >= 0) ::close(holder_fd_);
  master_fd_ = holder_fd_ = -1;
  if (!config_.link_path.empty()) ::unlink(config_.link_path.c_str());
  stats_.connected = false;
  out_.clear();
  pending_intact_ = -1;
}

std::string SimLms2xx::device_path() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return config_.link_path.empty() ? slave_path_ : config_.link_path;
}

std::string SimLms2xx::slave_path() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return slave_path_;
}

void SimLms2xx::inject_crc_errors(int count) {
  std::lock_guard<std::mutex> lock(mutex_);
  crc_faults_ += count;
}

void SimLms2xx::inject_truncated(int count) {
  std::lock_guard<std::mutex> lock(mutex_);
  truncated_faults_ += count;
}

void SimLms2xx::inject_garbage(int bursts) {
  std::lock_guard<std::mutex> lock(mutex_);
  garbage_faults_ += bursts;
}

void SimLms2xx::set_silent(bool silent) {
  std::lock_guard<std::mutex> lock(mutex_);
  silent_ = silent;
}

void SimLms2xx::limit_scans(std::int64_t count) {
  std::lock_guard<std::mutex> lock(mutex_);
  scan_budget_ = count;
}

SimLms2xxStats SimLms2xx::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

void SimLms2xx::disconnect() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!running_) {
    run_command(Command::kDisconnect);
    return;
  }
  command_ = Command::kDisconnect;
  done_.wait(lock, [this] { return command_ == Command::kNone; });
}

Status SimLms2xx::replug() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!running_) {
    run_command(Command::kReplug);
    return command_result_;
  }
  command_ = Command::kReplug;
  done_.wait(lock, [this] { return command_ == Command::kNone; });
  return command_result_;
}

void SimLms2xx::run_command(Command c) {
  command_result_ = Status::kOk;
  switch (c) {
    case Command::kDisconnect:
      close_pty();
      break;
    case Command::kReplug:
      close_pty();
      power_up();
      command_result_ = open_pty();
      break;
    case Command::kStop:
    case Command::kNone:
      break;
  }
}

void SimLms2xx::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    if (command_ != Command::kNone) {
      const Command c = command_;
      run_command(c);
      command_ = Command::kNone;
      done_.notify_all();
      if (c == Command::kStop) return;
      continue;
    }
    // Only this thread opens and closes the descriptors, so polling outside the lock is safe.
    const int fd = master_fd_;
    const bool want_out = !out_.empty();
    lock.unlock();
    pollfd p{};
    p.fd = fd;
    p.events = static_cast<short>(POLLIN | (want_out ? POLLOUT : 0));
    if (fd >= 0) {
      ::poll(&p, 1, kPollTimeoutMs);
    } else {
      ::usleep(kPollTimeoutMs * 1000);
    }
    lock.lock();
    if (fd < 0 || master_fd_ != fd) continue;
    if ((p.revents & POLLIN) != 0) {
      std::uint8_t buf[kReadChunkBytes];
      const ssize_t n = ::read(fd, buf, sizeof(buf));
      if (n > 0) on_input(buf, static_cast<std::size_t>(n));
    }
    flush_output();
    const std::uint64_t now_us = monotonic_us();
    if (stats_.streaming && !silent_ && scan_budget_ != 0 && out_.empty() && now_us >= next_scan_us_ &&
        slave_baud() == stats_.baud) {
      queue_scan();
      if (scan_budget_ > 0) --scan_budget_;
      next_scan_us_ = now_us + config_.scan_period_us;
      flush_output();
    }
  }
}

std::uint32_t SimLms2xx::slave_baud() const {
  termios tio{};
  if (holder_fd_ < 0 || tcgetattr(holder_fd_, &tio) != 0) return 0;
  return baud_of(cfgetispeed(&tio));
}

std::uint16_t SimLms2xx::value_count() const {
  return lms::variant_value_count(stats_.angle_deg, stats_.resolution_cdeg);
}

void SimLms2xx::on_input(const std::uint8_t* bytes, std::size_t n) {
  if (silent_) return;
  if (slave_baud() != stats_.baud) {  // on a real line: noise
    stats_.mismatched_bytes += static_cast<std::uint32_t>(n);
    parser_.reset();
    return;
  }
  Span<const std::uint8_t> in(bytes, n);
  for (;;) {
    const lms::Step s = parser_.feed(in);
    in = in.subspan(s.consumed, in.size());
    if (!s.event) break;
    if (s.event.kind == lms::EventKind::kTelegram) on_request(s.event.telegram);
  }
}

void SimLms2xx::on_request(const lms::Telegram& telegram) {
  const Result<lms::Request> r = lms::decode_request(telegram);
  if (!r.ok()) {
    ++stats_.naks;
    const std::uint8_t nak = lms::kNakByte;
    queue(&nak, 1);
    return;
  }
  ++stats_.requests;
  const std::uint8_t ack = lms::kAckByte;
  queue(&ack, 1);
  std::uint8_t buf[hal::kLmsMaxTelegramBytes];
  Result<std::size_t> n = Status::kInvalidArgument;
  const lms::Request& q = r.value();
  switch (q.kind) {
    case lms::RequestKind::kReset:
      flush_output();
      power_up();
      return;
    case lms::RequestKind::kRequestStatus: {
      const std::uint8_t data[] = {'S',
                                   'I',
                                   'M',
                                   'L',
                                   'M',
                                   'S',
                                   static_cast<std::uint8_t>(stats_.angle_deg),
                                   static_cast<std::uint8_t>(stats_.resolution_cdeg)};
      n = lms::encode_reply(lms::kReplyStatus, data, config_.status_byte, buf);
      break;
    }
    case lms::RequestKind::kSetVariant: {
      lms::VariantReply v;
      v.accepted = lms::variant_supported(q.angle_deg, q.resolution_cdeg);
      if (v.accepted) {
        stats_.angle_deg = q.angle_deg;
        stats_.resolution_cdeg = q.resolution_cdeg;
      }
      v.angle_deg = stats_.angle_deg;
      v.resolution_cdeg = stats_.resolution_cdeg;
      n = lms::encode_variant_reply(v, config_.status_byte, buf);
      break;
    }
    case lms::RequestKind::kChangeMode: {
      const std::uint8_t accepted = 0x00;
      n = lms::encode_reply(lms::kReplyChangeMode, Span<const std::uint8_t>(&accepted, 1),
                            config_.status_byte, buf);
      if (n.ok()) queue(buf, n.value());
      flush_output();  // the reply goes out at the old speed
      const std::uint32_t baud = lms::mode_baud(q.mode);
      if (baud != 0) {
        stats_.baud = baud;
        ++stats_.baud_changes;
      } else {
        stats_.streaming = q.mode == lms::Mode::kStreamAllValues;
        next_scan_us_ = monotonic_us();
      }
      return;
    }
    case lms::RequestKind::kRequestScan:
      queue_scan();
      return;
  }
  if (n.ok()) queue(buf, n.value());
}

void SimLms2xx::queue(const std::uint8_t* bytes, std::size_t n) {
  out_.insert(out_.end(), bytes, bytes + n);
}

void SimLms2xx::queue_scan() {
  const std::uint64_t index = stats_.scans_generated++;
  const std::uint16_t count = value_count();
  ranges_.assign(count, 0);
  config_.ranges(index, ranges_);
  words_.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    words_[i] =
        ranges_[i] == 0 ? lms::kNoValueCode : lms::scan_word_from_mm(ranges_[i], lms::RangeUnit::kMillimetre);
  }
  std::uint8_t buf[hal::kLmsMaxTelegramBytes];
  const Result<std::size_t> n =
      lms::encode_scan_reply(lms::RangeUnit::kMillimetre, words_, config_.status_byte, buf);
  if (!n.ok()) return;
  if (garbage_faults_ > 0) {
    --garbage_faults_;
    ++stats_.garbage_bursts_sent;
    // False starts: a bad length, then a plausible header whose CRC fails, then noise.
    const std::uint8_t false_starts[] = {0x02, 0x80, 0xFF, 0x7F, 0x02, 0x80, 0x03,
                                         0x00, 0xB1, 0x00, 0x00, 0x12, 0x34};
    queue(false_starts, sizeof(false_starts));
    for (std::size_t i = 0; i < kGarbageNoiseBytes; ++i) {
      garbage_seed_ = garbage_seed_ * 1103515245u + 12345u;
      const std::uint8_t b = static_cast<std::uint8_t>(garbage_seed_ >> 16);
      queue(&b, 1);
    }
  }
  if (crc_faults_ > 0) {
    --crc_faults_;
    ++stats_.crc_faults_sent;
    buf[n.value() - 1] ^= 0x5A;
    queue(buf, n.value());
  } else if (truncated_faults_ > 0) {
    --truncated_faults_;
    ++stats_.truncated_sent;
    queue(buf, n.value() / 2);
  } else {
    queue(buf, n.value());
    pending_intact_ = static_cast<std::int64_t>(index);
  }
}

void SimLms2xx::flush_output() {
  while (!out_.empty() && master_fd_ >= 0) {
    const ssize_t n = ::write(master_fd_, out_.data(), out_.size());
    if (n <= 0) {
      if (n < 0 && errno == EINTR) continue;
      return;  // EAGAIN: the reader is slow; try again on POLLOUT
    }
    out_.erase(out_.begin(), out_.begin() + n);
  }
  if (out_.empty() && pending_intact_ >= 0) {
    ++stats_.intact_scans_sent;
    if (stats_.intact_indices.size() < stats_.intact_indices.capacity())
      stats_.intact_indices.push_back(static_cast<std::uint64_t>(pending_intact_));
    pending_intact_ = -1;
  }
}

}  // namespace hybridloc::sim
