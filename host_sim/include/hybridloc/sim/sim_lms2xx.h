// SimLms2xx: a simulated SICK LMS2xx on a pseudo-terminal. The driver under test opens the pty slave
// (or the stable symlink `link_path` that follows replugs, like a udev by-id link) and talks to it with
// the real telegrams; the simulator answers from the master side with the same hal codecs.
//
// Model: powers up at 9600 baud, not streaming, 180° / 0.5° (361 values). Every request gets an ACK
// (or a NAK for a malformed one) and its reply telegram. A baud mode change is answered at the old
// speed, then the simulator switches; the pty's speed is only an attribute, so the simulator reads
// the slave's termios speed and ignores bytes (and sends no scans) while it differs from its own,
// as a real unit would only see noise. Streaming (mode 0x24) sends a 0xB0 scan every scan_period_us
// when the output is drained (a slow reader throttles the stream; nothing is dropped).
// Faults: CRC errors, truncated telegrams, garbage bursts (applied to the next scans), silence,
// disconnect (the master is closed: the slave hangs up) and replug (a new pty at power-up state).
//
// Threading: the device runs in its own thread (poll with 1 ms timeouts); the public methods are
// thread-safe. Host code: std allowed.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "hybridloc/algo/geometry.h"
#include "hybridloc/base/status.h"
#include "hybridloc/hal/lms2xx_parser.h"

namespace hybridloc::sim {

class Simulator;

// Fills `ranges_mm` (already sized to the variant's value count, beam 0 at -90° in the laser frame)
// for scan number `scan_index` (0, 1, ... counting every scan the unit sends, intact or not).
// 0 means no valid value; above 8182 mm means beyond the maximum range.
using LmsRangeSource = std::function<void(std::uint64_t scan_index, std::vector<std::uint32_t>& ranges_mm)>;

// Ranges by ray casting in a Simulator's world from one laser mounted at `mount` (robot frame) on a
// robot at `robot_in_world`; noise-free, max range 8000 mm. The world is copied.
LmsRangeSource simulator_range_source(const Simulator& simulator, const algo::Pose2& robot_in_world,
                                      const algo::Pose2& mount);
// The same for a robot that moves: `robot_in_world` is asked for the pose at every scan (from the
// unit's thread: it must be thread-safe).
LmsRangeSource simulator_range_source(const Simulator& simulator, std::function<algo::Pose2()> robot_in_world,
                                      const algo::Pose2& mount);

struct SimLms2xxConfig {
  std::string link_path;                 // if set: a symlink to the current slave, updated on replug
  std::uint64_t scan_period_us = 13333;  // streaming rate (75 Hz)
  LmsRangeSource ranges;                 // default: beam i of scan k = 1000 + 10 * i + k % 1000 mm
  std::uint8_t status_byte = 0x00;       // status byte of every reply
};

struct SimLms2xxStats {
  std::uint32_t baud = 9600;
  bool streaming = false;
  bool connected = false;
  std::uint16_t angle_deg = 180;
  std::uint16_t resolution_cdeg = 50;
  std::uint32_t requests = 0;  // requests decoded
  std::uint32_t naks = 0;      // malformed requests answered with NAK
  std::uint32_t baud_changes = 0;
  std::uint32_t mismatched_bytes = 0;   // bytes received while the slave's speed differed
  std::uint64_t scans_generated = 0;    // every scan, intact or faulted
  std::uint64_t intact_scans_sent = 0;  // scans written whole with a good CRC
  std::uint32_t crc_faults_sent = 0;
  std::uint32_t truncated_sent = 0;
  std::uint32_t garbage_bursts_sent = 0;
  std::vector<std::uint64_t> intact_indices;  // scan_index of every intact scan, in order
};

class SimLms2xx {
 public:
  explicit SimLms2xx(SimLms2xxConfig config = SimLms2xxConfig());
  ~SimLms2xx();
  SimLms2xx(const SimLms2xx&) = delete;
  SimLms2xx& operator=(const SimLms2xx&) = delete;

  // Creates the pty and starts the device thread. kIoError when no pty can be made.
  Status start();
  void stop();

  // The path a driver opens: link_path when set, else the current slave.
  std::string device_path() const;
  std::string slave_path() const;

  // Faults, applied to the next scans sent.
  void inject_crc_errors(int count);
  void inject_truncated(int count);  // the first half of the telegram only, then the next scan
  void inject_garbage(int bursts);   // a burst of noise incl. false starts before the next scan
  // Silent: reads and ignores everything, sends nothing (a hung unit).
  void set_silent(bool silent);
  // Stream at most `count` more scans, then hold (negative: unlimited, the default).
  void limit_scans(std::int64_t count);
  // Closes the master: the driver's slave hangs up. Returns when done.
  void disconnect();
  // A new pty (and link) with the unit at power-up state (9600, not streaming). Returns when done.
  Status replug();

  SimLms2xxStats stats() const;

 private:
  enum class Command { kNone, kDisconnect, kReplug, kStop };

  void run();
  Status open_pty();  // thread or start(): creates master_fd_, holder_fd_, slave_path_, link
  void close_pty();
  void power_up();
  std::uint32_t slave_baud() const;
  void on_input(const std::uint8_t* bytes, std::size_t n);
  void on_request(const hal::lms2xx::Telegram& telegram);
  void queue(const std::uint8_t* bytes, std::size_t n);
  void queue_scan();
  void flush_output();
  std::uint16_t value_count() const;
  void run_command(Command c);

  SimLms2xxConfig config_;
  mutable std::mutex mutex_;
  std::condition_variable done_;
  std::thread thread_;
  Command command_ = Command::kNone;
  Status command_result_ = Status::kOk;
  bool running_ = false;

  int master_fd_ = -1;
  int holder_fd_ = -1;  // our own slave descriptor: keeps the master free of EIO between opens
  std::string slave_path_;
  hal::lms2xx::StreamParser parser_{hal::lms2xx::Direction::kToScanner};
  std::vector<std::uint8_t> out_;
  std::uint64_t next_scan_us_ = 0;

  SimLms2xxStats stats_;
  bool silent_ = false;
  int crc_faults_ = 0;
  int truncated_faults_ = 0;
  int garbage_faults_ = 0;
  std::int64_t scan_budget_ = -1;
  std::int64_t pending_intact_ = -1;  // index of the intact scan in out_, committed once written
  std::uint32_t garbage_seed_ = 12345;
  std::vector<std::uint32_t> ranges_;
  std::vector<std::uint16_t> words_;
};

}  // namespace hybridloc::sim
