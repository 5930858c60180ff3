// Lms2xxScanner: the LaserScanner for one SICK LMS2xx on a SerialPort, built on the pure codecs in
// lms2xx.h, lms2xx_parser.h and lms2xx_scan.h.
//
// start(): open the port at 9600 baud (the power-up speed) unless open; find the unit's current
// speed (9600, the target, then the others: status request 0x31 -> ACK + 0xB1 at each); set the
// variant (0x3B, read back); switch to the target speed (0x20 0x40/0x41/0x42/0x48 -> ACK + 0xA0
// accepted, then change the port's speed and verify with a status request); start streaming
// (0x20 0x24). start() is also the recovery path: after silence (read_scan() gave kTimeout) it
// re-negotiates from whatever speed the unit is at; after an unplug (kDeviceUnavailable) it reopens.
//
// read_scan(): feeds the line into the StreamParser and returns the next 0xB0 telegram with a good
// CRC as a LaserScan in mm (beam 0 at -angle/2, counter-clockwise). CRC errors, truncated and garbage
// telegrams are counted and dropped; the parser rescans their bytes, so the next valid telegram is
// never lost. When bytes of a candidate are pending and the line stays quiet for inter_byte_gap_ms,
// the candidate is declared truncated. Time stamps and deadlines come from the Clock, which must run
// in real time (MonotonicClock): the port waits in real time.
//
// No heap. The object holds a decoded scan and receive buffers (~5 KiB): keep it in static storage.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/base/status.h"
#include "hybridloc/hal/clock.h"
#include "hybridloc/hal/laser_scanner.h"
#include "hybridloc/hal/lms2xx.h"
#include "hybridloc/hal/lms2xx_parser.h"
#include "hybridloc/hal/lms2xx_scan.h"
#include "hybridloc/hal/serial_port.h"

namespace hybridloc::hal {

inline constexpr std::uint32_t kLmsPowerUpBaud = 9600;
inline constexpr std::size_t kLmsRxChunkBytes = 1024;  // bytes per read from the port

struct Lms2xxConfig {
  const char* path = nullptr;             // copied (kSerialPathCapacity)
  std::uint32_t target_baud = 500000;     // 9600, 19200, 38400 or 500000
  std::uint16_t angle_deg = 180;          // variant: 180 or 100
  std::uint16_t resolution_cdeg = 50;     // 1/100 degree: 25, 50 or 100
  std::uint32_t reply_timeout_ms = 1000;  // request -> ACK + reply
  std::uint32_t mode_timeout_ms = 3000;   // mode change -> ACK + reply
  std::uint32_t write_timeout_ms = 200;
  std::uint32_t inter_byte_gap_ms = 50;  // quiet line with a pending candidate -> truncated
};

struct Lms2xxCounters {
  std::uint32_t starts = 0;           // start() calls that reached streaming
  std::uint32_t start_failures = 0;   // start() calls that failed
  std::uint32_t reopens = 0;          // port opened again after a disconnect
  std::uint32_t baud_probes = 0;      // status requests sent while searching the unit's speed
  std::uint32_t scans = 0;            // intact scans delivered
  std::uint32_t bad_scans = 0;        // 0xB0 telegrams with a good CRC that did not decode
  std::uint32_t other_telegrams = 0;  // good telegrams not expected where they came
  std::uint32_t naks = 0;             // requests refused with NAK
  std::uint32_t refused = 0;          // replies that refused a mode or variant
  std::uint32_t timeouts = 0;         // read_scan() or request waits that timed out
  std::uint32_t disconnects = 0;      // kDeviceUnavailable seen
  std::uint32_t crc_errors = 0;       // from the stream parser, summed over restarts
  std::uint32_t truncated = 0;
  std::uint32_t bad_length = 0;
  std::uint32_t garbage_bytes = 0;
};

class Lms2xxScanner final : public LaserScanner {
 public:
  Lms2xxScanner(SerialPort& port, const Clock& clock, const Lms2xxConfig& config);

  Status start() override;
  Status read_scan(LaserScan* scan, std::uint32_t timeout_ms) override;
  Status status() const override { return status_; }

  bool streaming() const { return streaming_; }
  // Counters, with the stream parser's counters folded in.
  Lms2xxCounters counters() const;

 private:
  Status bring_up();
  Status find_baud();
  // Sends `request`, waits for the ACK and then for a reply telegram with `reply_command`; the reply
  // points into the parser: use it before the next call.
  Status transact(const lms2xx::Request& request, std::uint8_t reply_command, std::uint32_t timeout_ms,
                  lms2xx::Reply* reply);
  Status change_mode(lms2xx::Mode mode);
  Status status_request();
  // The next parser event before deadline_us: kOk, kTimeout or a port error.
  Status next_event(std::uint64_t deadline_us, lms2xx::Event* event);
  void reset_stream();  // forget buffered bytes (after a flush or a speed change)
  Status note(Status s);
  Status fill(const lms2xx::Scan& decoded, LaserScan* scan);

  SerialPort& port_;
  const Clock& clock_;
  Lms2xxConfig config_;
  char path_[kSerialPathCapacity] = {};
  bool was_open_ = false;
  bool streaming_ = false;
  Status status_ = Status::kDeviceUnavailable;
  Lms2xxCounters counters_;
  lms2xx::ParserCounters parser_base_;  // parser counters before its last reset
  lms2xx::StreamParser parser_{lms2xx::Direction::kFromScanner};
  std::uint8_t rx_[kLmsRxChunkBytes] = {};
  std::size_t rx_pos_ = 0;
  std::size_t rx_len_ = 0;
  lms2xx::Scan decoded_;
  std::uint32_t sequence_ = 0;
};

}  // namespace hybridloc::hal
