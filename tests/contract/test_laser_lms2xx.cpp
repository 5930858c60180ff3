// Contract: the real Lms2xxScanner over TermiosSerialPort on a pseudo-terminal against SimLms2xx.
#include <stdlib.h>
#include <unistd.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "hybridloc/base/math.h"
#include "hybridloc/hal/clock.h"
#include "hybridloc/hal/lms2xx_scanner.h"
#include "hybridloc/hal/scan_merger.h"
#include "hybridloc/hal/termios_serial_port.h"
#include "hybridloc/sim/sim_lms2xx.h"
#include "support/heap_guard.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;

namespace {

constexpr std::uint32_t kScanTimeoutMs = 1000;  // "must arrive": generous
constexpr std::uint32_t kQuietMs = 150;         // "must not arrive": the sim streams every 2 ms

MonotonicClock g_clock;
std::optional<sim::SimLms2xx> g_sim;
std::optional<TermiosSerialPort> g_port;
std::optional<Lms2xxScanner> g_scanner;
LaserScan g_scan;
std::string g_dir;
std::string g_link;

Lms2xxConfig test_config(std::uint32_t baud) {
  Lms2xxConfig c;
  c.path = g_link.c_str();
  c.target_baud = baud;
  c.reply_timeout_ms = 100;  // the sim answers at once; keeps the baud search short
  c.mode_timeout_ms = 300;
  return c;
}

void make_sim(std::uint64_t period_us = 2000) {
  sim::SimLms2xxConfig c;
  c.link_path = g_link;
  c.scan_period_us = period_us;
  g_sim.emplace(c);
  LONGS_EQUAL(static_cast<int>(Status::kOk), static_cast<int>(g_sim->start()));
}

void make_scanner(std::uint32_t baud = 500000) {
  g_scanner.reset();
  g_port.emplace();
  g_scanner.emplace(*g_port, g_clock, test_config(baud));
}

// The default sim range source: beam i of scan k is 1000 + 10 i + k mm (k < 1000). Returns k, or -1
// when the scan does not have that shape.
long scan_index_of(const LaserScan& s) {
  if (s.count != 361 || s.code[0] != BeamCode::kValid) return -1;
  const long k = static_cast<long>(s.range_mm[0]) - 1000;
  for (std::size_t i = 0; i < s.count; ++i) {
    if (s.code[i] != BeamCode::kValid || s.range_mm[i] != 1000 + 10 * i + static_cast<std::uint32_t>(k))
      return -1;
  }
  return k;
}

// Reads until the line is quiet for kQuietMs; appends each scan's index. Returns the last status.
Status drain(std::vector<long>* indices, int max_scans = 10000) {
  for (int i = 0; i < max_scans; ++i) {
    const Status s = g_scanner->read_scan(&g_scan, kQuietMs);
    if (s != Status::kOk) return s;
    if (indices != nullptr) indices->push_back(scan_index_of(g_scan));
  }
  return Status::kOk;
}

#define STATUS_EQUAL(expected, actual) LONGS_EQUAL(static_cast<int>(expected), static_cast<int>(actual))

}  // namespace

TEST_GROUP(LaserLms2xxContract){void setup() override{char tmpl[] = "/tmp/hybridloc-lms-XXXXXX";
CHECK(mkdtemp(tmpl) != nullptr);
g_dir = tmpl;
g_link = g_dir + "/ttyLMS";
}
void teardown() override {
  g_scanner.reset();
  g_port.reset();
  g_sim.reset();
  ::rmdir(g_dir.c_str());
  g_dir.clear();
  g_link.clear();
  std::string().swap(g_dir);
  std::string().swap(g_link);
}
}
;

TEST(LaserLms2xxContract, BringsUpAt500kAndStreamsTheSimulatorsRanges) {
  make_sim();
  make_scanner(500000);
  STATUS_EQUAL(Status::kOk, g_scanner->start());
  const sim::SimLms2xxStats st = g_sim->stats();
  LONGS_EQUAL(500000, st.baud);
  CHECK(st.streaming);
  LONGS_EQUAL(500000, g_port->baud());
  long previous = -1;
  for (int i = 0; i < 20; ++i) {
    STATUS_EQUAL(Status::kOk, g_scanner->read_scan(&g_scan, kScanTimeoutMs));
    const long k = scan_index_of(g_scan);
    CHECK(k >= 0);
    if (previous >= 0) LONGS_EQUAL(previous + 1, k);  // no fault: consecutive scans
    previous = k;
    DOUBLES_EQUAL(-kPi / 2.0, g_scan.first_angle_rad, 1e-12);
    DOUBLES_EQUAL(kPi / 360.0, g_scan.step_rad, 1e-12);
    DOUBLES_EQUAL(kPi / 2.0, g_scan.first_angle_rad + 360 * g_scan.step_rad, 1e-9);
  }
  LONGS_EQUAL(20, g_scanner->counters().scans);
  LONGS_EQUAL(0, g_scanner->counters().crc_errors);
}

TEST(LaserLms2xxContract, BringsUpAtEveryStandardBaud) {
  const std::uint32_t bauds[] = {9600, 19200, 38400};
  for (const std::uint32_t baud : bauds) {
    make_sim();
    make_scanner(baud);
    STATUS_EQUAL(Status::kOk, g_scanner->start());
    LONGS_EQUAL(baud, g_sim->stats().baud);
    STATUS_EQUAL(Status::kOk, g_scanner->read_scan(&g_scan, kScanTimeoutMs));
    CHECK(scan_index_of(g_scan) >= 0);
    g_scanner.reset();
    g_port.reset();
    g_sim.reset();
  }
}

TEST(LaserLms2xxContract, CrcTruncatedAndGarbageTelegramsLoseNoIntactScan) {
  make_sim();
  g_sim->limit_scans(0);
  make_scanner();
  STATUS_EQUAL(Status::kOk, g_scanner->start());
  g_sim->inject_garbage(4);
  g_sim->inject_crc_errors(3);
  g_sim->inject_truncated(3);
  g_sim->limit_scans(40);
  std::vector<long> received;
  for (int i = 0; i < 34; ++i) {  // the intact ones; a generous timeout each, so load cannot fail it
    STATUS_EQUAL(Status::kOk, g_scanner->read_scan(&g_scan, kScanTimeoutMs));
    received.push_back(scan_index_of(g_scan));
  }
  STATUS_EQUAL(Status::kTimeout, drain(&received));  // and nothing more
  const sim::SimLms2xxStats st = g_sim->stats();
  LONGS_EQUAL(40, st.scans_generated);
  LONGS_EQUAL(3, st.crc_faults_sent);
  LONGS_EQUAL(3, st.truncated_sent);
  LONGS_EQUAL(4, st.garbage_bursts_sent);
  LONGS_EQUAL(34, st.intact_scans_sent);
  // Exactly the intact scans, in order, each with the right ranges.
  LONGS_EQUAL(st.intact_indices.size(), received.size());
  for (std::size_t i = 0; i < received.size(); ++i) LONGS_EQUAL(st.intact_indices[i], received[i]);
  const Lms2xxCounters c = g_scanner->counters();
  CHECK(c.crc_errors >= 6);  // the CRC faults, and each truncated candidate that swallowed the next
  CHECK(c.garbage_bytes > 0);
  CHECK(c.bad_length >= 4);  // one false start with length 0x7FFF per burst
}

TEST(LaserLms2xxContract, TruncatedTelegramAtTheEndIsDroppedAfterAQuietGap) {
  make_sim();
  g_sim->limit_scans(0);
  make_scanner();
  STATUS_EQUAL(Status::kOk, g_scanner->start());
  g_sim->inject_truncated(1);
  g_sim->limit_scans(1);
  for (int i = 0; i < 1000 && g_sim->stats().truncated_sent == 0; ++i) ::usleep(1000);
  LONGS_EQUAL(1, g_sim->stats().truncated_sent);  // half a telegram is on the line, then nothing
  STATUS_EQUAL(Status::kTimeout, g_scanner->read_scan(&g_scan, kQuietMs));
  LONGS_EQUAL(1, g_scanner->counters().truncated);
  g_sim->limit_scans(1);
  STATUS_EQUAL(Status::kOk, g_scanner->read_scan(&g_scan, kScanTimeoutMs));
  LONGS_EQUAL(1, scan_index_of(g_scan));
  LONGS_EQUAL(1, g_scanner->counters().scans);
}

TEST(LaserLms2xxContract, SilenceTimesOutAndReinitRecovers) {
  make_sim();
  make_scanner();
  STATUS_EQUAL(Status::kOk, g_scanner->start());
  STATUS_EQUAL(Status::kOk, g_scanner->read_scan(&g_scan, kScanTimeoutMs));
  g_sim->set_silent(true);
  STATUS_EQUAL(Status::kTimeout, drain(nullptr));
  STATUS_EQUAL(Status::kTimeout, g_scanner->status());
  STATUS_EQUAL(Status::kTimeout, g_scanner->start());  // still silent: a clear status, no hang
  CHECK(!g_scanner->streaming());
  STATUS_EQUAL(Status::kTimeout, g_scanner->read_scan(&g_scan, 10));
  g_sim->set_silent(false);
  STATUS_EQUAL(Status::kOk, g_scanner->start());
  STATUS_EQUAL(Status::kOk, g_scanner->read_scan(&g_scan, kScanTimeoutMs));
  CHECK(scan_index_of(g_scan) >= 0);
  LONGS_EQUAL(2, g_scanner->counters().starts);
}

TEST(LaserLms2xxContract, RenegotiationAfterSilenceDoesNotAllocate) {
  // Covered: the driver's whole re-initialisation (status request, baud search, mode changes over
  // TermiosSerialPort) and the simulator thread answering it, which works within capacity it
  // reserved at construction (output queue, scan buffers, intact-scan log).
  make_sim();
  make_scanner();
  STATUS_EQUAL(Status::kOk, g_scanner->start());
  STATUS_EQUAL(Status::kOk, g_scanner->read_scan(&g_scan, kScanTimeoutMs));
  g_sim->set_silent(true);
  STATUS_EQUAL(Status::kTimeout, drain(nullptr));
  STATUS_EQUAL(Status::kTimeout, g_scanner->status());
  g_sim->set_silent(false);
  test::HeapGuard guard;
  const Status started = g_scanner->start();
  const Status read = g_scanner->read_scan(&g_scan, kScanTimeoutMs);
  const std::size_t allocations = guard.stop();
  STATUS_EQUAL(Status::kOk, started);
  STATUS_EQUAL(Status::kOk, read);
  CHECK(scan_index_of(g_scan) >= 0);
  LONGS_EQUAL(2, g_scanner->counters().starts);
  LONGS_EQUAL(0, allocations);
}

TEST(LaserLms2xxContract, UnplugGivesDeviceUnavailableAndReplugReconnects) {
  make_sim();
  make_scanner();
  STATUS_EQUAL(Status::kOk, g_scanner->start());
  STATUS_EQUAL(Status::kOk, g_scanner->read_scan(&g_scan, kScanTimeoutMs));
  g_sim->disconnect();
  STATUS_EQUAL(Status::kDeviceUnavailable, drain(nullptr));
  STATUS_EQUAL(Status::kDeviceUnavailable, g_scanner->read_scan(&g_scan, 10));
  STATUS_EQUAL(Status::kDeviceUnavailable, g_scanner->start());  // the device node is gone
  STATUS_EQUAL(Status::kOk, g_sim->replug());                    // at power-up state: 9600 baud
  STATUS_EQUAL(Status::kOk, g_scanner->start());
  LONGS_EQUAL(500000, g_sim->stats().baud);
  STATUS_EQUAL(Status::kOk, g_scanner->read_scan(&g_scan, kScanTimeoutMs));
  CHECK(scan_index_of(g_scan) >= 0);
  const Lms2xxCounters c = g_scanner->counters();
  LONGS_EQUAL(1, c.reopens);
  CHECK(c.disconnects >= 1);
}

TEST(LaserLms2xxContract, RestartedDriverFindsTheUnitAtItsCurrentSpeed) {
  make_sim();
  make_scanner();
  STATUS_EQUAL(Status::kOk, g_scanner->start());
  make_scanner();  // a new driver process: the port opens at 9600, the unit streams at 500k
  STATUS_EQUAL(Status::kOk, g_scanner->start());
  CHECK(g_scanner->counters().baud_probes >= 2);
  LONGS_EQUAL(1, g_sim->stats().baud_changes);  // no second baud change was needed
  STATUS_EQUAL(Status::kOk, g_scanner->read_scan(&g_scan, kScanTimeoutMs));
  CHECK(scan_index_of(g_scan) >= 0);
}

TEST(LaserLms2xxContract, MissingDeviceIsAClearError) {
  g_link = g_dir + "/no-such-tty";
  make_scanner();
  STATUS_EQUAL(Status::kDeviceUnavailable, g_scanner->start());
  STATUS_EQUAL(Status::kDeviceUnavailable, g_scanner->read_scan(&g_scan, 10));
  STATUS_EQUAL(Status::kInvalidArgument, g_scanner->read_scan(nullptr, 10));
}

TEST(LaserLms2xxContract, SteadyStateReadScanDoesNotAllocate) {
  make_sim();
  make_scanner();
  STATUS_EQUAL(Status::kOk, g_scanner->start());
  STATUS_EQUAL(Status::kOk, g_scanner->read_scan(&g_scan, kScanTimeoutMs));
  int ok_count = 0;
  test::HeapGuard guard;
  for (int i = 0; i < 30; ++i)
    ok_count += g_scanner->read_scan(&g_scan, kScanTimeoutMs) == Status::kOk ? 1 : 0;
  const std::size_t allocations = guard.stop();
  LONGS_EQUAL(30, ok_count);
  LONGS_EQUAL(0, allocations);
}
