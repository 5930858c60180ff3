// The record mode inside the service, in-process: a board of two fake lasers (no pan/tilt, no camera,
// no odometry of its own) and a RecordFile in memory. What the sim board cannot show: a recording
// without any odometry has no /odom, the `odom` command's poses become the /odom messages, nothing is
// allocated from record_start to record_stop, and a full medium ends the recording while the service
// goes on answering.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "hybridloc/firmware/board.h"
#include "hybridloc/firmware/json_writer.h"
#include "hybridloc/firmware/recorder.h"
#include "hybridloc/firmware/service.h"
#include "support/heap_guard.h"
#include "support/mcap_walk.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::firmware;

namespace {

// A 180-beam unit in a round room: every beam 2 m. Both units give the same stamp (no skew).
class FakeLaser final : public hal::LaserScanner {
 public:
  explicit FakeLaser(const std::uint64_t* clock_us) : clock_us_(clock_us) {}
  Status start() override { return Status::kOk; }
  Status read_scan(hal::LaserScan* scan, std::uint32_t timeout_ms) override {
    (void)timeout_ms;
    scan->stamp_us = *clock_us_;
    scan->sequence = ++sequence_;
    scan->first_angle_rad = -kPi / 2.0;
    scan->step_rad = kPi / 180.0;
    scan->count = 181;
    for (std::uint16_t i = 0; i < scan->count; ++i) {
      scan->range_mm[i] = 2000;
      scan->code[i] = hal::BeamCode::kValid;
    }
    return Status::kOk;
  }
  Status status() const override { return Status::kOk; }

 private:
  const std::uint64_t* clock_us_;
  std::uint32_t sequence_ = 0;
};

class FakeBoard final : public Board {
 public:
  const char* name() const override { return "fake"; }
  Status start() override { return Status::kOk; }
  hal::PanTilt* pan_tilt() override { return nullptr; }
  hal::LaserScanner* laser(std::size_t unit) override { return unit < 2 ? &lasers_[unit] : nullptr; }
  hal::StereoCamera* camera() override { return nullptr; }
  const BoardGeometry& geometry() const override { return geometry_; }
  std::uint64_t now_us() const override { return clock_us_; }
  void pump(std::uint32_t ms) override { clock_us_ += 1000u * (ms == 0 ? 1 : ms); }

 private:
  std::uint64_t clock_us_ = 5000000;
  FakeLaser lasers_[2] = {FakeLaser(&clock_us_), FakeLaser(&clock_us_)};
  BoardGeometry geometry_;
};

// A RecordFile in memory that holds at most `limit` bytes: a write past it fails as a full disk
// would ("No space left on device") and the content is cut back to the last commit.
class MemoryRecordFile final : public RecordFile {
 public:
  void set_limit(std::size_t limit) { limit_ = limit; }
  Status open(const char* name) override {
    (void)name;
    size_ = durable_ = 0;
    failed_ = false;
    reason_ = "ok";
    return Status::kOk;
  }
  Status write(Span<const std::uint8_t> bytes) override {
    if (failed_ || size_ + bytes.size() > limit_) {
      failed_ = true;
      size_ = durable_;
      reason_ = "No space left on device";
      return Status::kIoError;
    }
    std::memcpy(data_ + size_, bytes.data(), bytes.size());
    size_ += bytes.size();
    return Status::kOk;
  }
  Status commit() override {
    if (failed_) return Status::kIoError;
    durable_ = size_;
    return Status::kOk;
  }
  Status sync() override { return commit(); }
  Status close() override { return commit(); }
  const char* reason() const override { return reason_; }
  std::uint64_t bytes_durable() const override { return durable_; }
  std::vector<std::uint8_t> bytes() const { return std::vector<std::uint8_t>(data_, data_ + size_); }

 private:
  static constexpr std::size_t kCapacity = 1 << 20;
  std::uint8_t data_[kCapacity] = {};
  std::size_t size_ = 0;
  std::size_t durable_ = 0;
  std::size_t limit_ = kCapacity;
  bool failed_ = false;
  const char* reason_ = "ok";
};

// One service for the whole group (megabytes: static storage), booted on a new board per test.
LocalizationService g_service;
FakeBoard g_board;
MemoryRecordFile g_file;
std::uint8_t g_message[record_message_max_bytes(kEyeMaxWidthPx * kEyeMaxHeightPx)];
char g_answer[kAnswerMaxBytes];

std::string ask(const char* request) {
  JsonWriter out{Span<char>(g_answer, sizeof g_answer)};
  g_service.handle(Span<const char>(request, std::strlen(request)), out);
  return std::string(out.c_str(), out.size());
}

// Asks without building a string (for the allocation check); true when the answer contains `what`.
bool ask_contains(const char* request, const char* what) {
  JsonWriter out{Span<char>(g_answer, sizeof g_answer)};
  g_service.handle(Span<const char>(request, std::strlen(request)), out);
  return std::strstr(out.c_str(), what) != nullptr;
}

void boot_once() {
  static bool booted = false;
  if (booted) return;
  booted = true;
  g_service.set_record_file(&g_file, Span<std::uint8_t>(g_message, sizeof g_message));
  g_service.boot(g_board, ServiceConfig(), "none.map", Span<const std::uint8_t>(), "no map in this test");
}

}  // namespace

TEST_GROUP(FirmwareRecordService){void setup() override{boot_once();
g_file.set_limit(1 << 20);
}
}
;

TEST(FirmwareRecordService, TheOdomCommandsPosesAreTheOdomMessages) {
  STRCMP_CONTAINS("\"recording\"",
                  ask("{\"cmd\":\"record_start\",\"path\":\"b.mcap\",\"images\":false}").c_str());
  const std::string o = ask("{\"cmd\":\"odom\",\"x_mm\":100,\"y_mm\":-50,\"theta_deg\":90}");
  STRCMP_CONTAINS("\"source\":\"odom command\"", o.c_str());
  STRCMP_CONTAINS("\"station\":0", ask("{\"cmd\":\"record_node\",\"name\":\"hall\"}").c_str());
  STRCMP_CONTAINS("\"station\":1", ask("{\"cmd\":\"record_node\",\"name\":\"hall\"}").c_str());
  const std::string status = ask("{\"cmd\":\"record_status\"}");
  STRCMP_CONTAINS("\"odometry\":\"odom command\"", status.c_str());
  STRCMP_CONTAINS("\"nodes\":1", status.c_str());
  STRCMP_CONTAINS("\"closed\"", ask("{\"cmd\":\"record_stop\"}").c_str());
  const test::McapWalk w = test::walk_mcap(g_file.bytes());
  CHECK_TEXT(w.complete(), w.error.c_str());
  LONGS_EQUAL(3, w.count("/scan"));  // after the odom request, and one at each mark
  LONGS_EQUAL(3, w.count("/odom"));
  LONGS_EQUAL(2, w.count("/hybridloc/node"));
  CHECK(w.log_times_ordered);
}

TEST(FirmwareRecordService, RecordingAllocatesNothing) {
  test::HeapGuard guard;
  CHECK(ask_contains("{\"cmd\":\"record_start\",\"path\":\"c.mcap\"}", "\"recording\""));
  for (int i = 0; i < 5; ++i) g_service.idle();
  CHECK(ask_contains("{\"cmd\":\"odom\",\"x_mm\":200,\"y_mm\":0,\"theta_deg\":0}", "\"ok\""));
  CHECK(ask_contains("{\"cmd\":\"record_node\",\"name\":\"kitchen\"}", "\"recorded\""));
  CHECK(ask_contains("{\"cmd\":\"record_status\"}", "\"recording\""));
  CHECK(ask_contains("{\"cmd\":\"health\"}", "\"recorder\""));
  CHECK(ask_contains("{\"cmd\":\"record_stop\"}", "\"closed\""));
  LONGS_EQUAL(0, guard.stop());
  const test::McapWalk w = test::walk_mcap(g_file.bytes());
  CHECK_TEXT(w.complete(), w.error.c_str());
  LONGS_EQUAL(7, w.count("/scan"));  // five idle, the odom's, the mark's
}

TEST(FirmwareRecordService, AFullMediumEndsTheRecordingAndTheServiceGoesOn) {
  g_file.set_limit(20000);  // the header and a scan or two
  STRCMP_CONTAINS("\"recording\"", ask("{\"cmd\":\"record_start\",\"path\":\"d.mcap\"}").c_str());
  for (int i = 0; i < 10; ++i) g_service.idle();
  const std::string status = ask("{\"cmd\":\"record_status\"}");
  STRCMP_CONTAINS("\"state\":\"failed\"", status.c_str());
  STRCMP_CONTAINS("No space left on device", status.c_str());
  STRCMP_CONTAINS("recording failed", ask("{\"cmd\":\"record_node\",\"name\":\"x\"}").c_str());
  STRCMP_CONTAINS("\"status\":\"not_localized\"", ask("{\"cmd\":\"localize\"}").c_str());
  STRCMP_CONTAINS("No space left on device", ask("{\"cmd\":\"health\"}").c_str());
  STRCMP_CONTAINS("\"status\":\"failed\"", ask("{\"cmd\":\"record_stop\"}").c_str());
  const test::McapWalk w = test::walk_mcap(g_file.bytes());
  CHECK_TEXT(w.error.empty(), w.error.c_str());
  CHECK(!w.cut);
  CHECK(!w.footer);
  CHECK(w.count("/scan") >= 1);
}

// Declared last: CppUTest runs a group's tests last to first, and this one needs a service that was
// never given an `odom` pose (the service is shared by the group).
TEST(FirmwareRecordService, WithoutOdometryTheScansHaveNoOdom) {
  STRCMP_CONTAINS("\"odometry\":\"none\"", ask("{\"cmd\":\"record_start\",\"path\":\"a.mcap\"}").c_str());
  const std::string node = ask("{\"cmd\":\"record_node\",\"name\":\"hall\"}");
  STRCMP_CONTAINS("\"status\":\"recorded\",\"node\":\"hall\",\"station\":0,\"views\":0", node.c_str());
  STRCMP_CONTAINS("camera absent", node.c_str());
  STRCMP_CONTAINS("\"closed\"", ask("{\"cmd\":\"record_stop\"}").c_str());
  const test::McapWalk w = test::walk_mcap(g_file.bytes());
  CHECK_TEXT(w.complete(), w.error.c_str());
  LONGS_EQUAL(0, w.count("/odom"));
  LONGS_EQUAL(1, w.count("/scan"));
  LONGS_EQUAL(1, w.count("/hybridloc/node"));
}
