// One contract suite for every StereoCamera: the real V4l2StereoCamera over the simulated V4L2
// device (host_sim SimV4l2Device), and RecordedStereoCamera over PGM files written here.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "hybridloc/hal/clock.h"
#include "hybridloc/hal/image.h"
#include "hybridloc/hal/recorded_stereo_camera.h"
#include "hybridloc/hal/v4l2_stereo_camera.h"
#include "hybridloc/sim/sim_stereo_camera.h"
#include "support/heap_guard.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;
using hybridloc::sim::PatternFrameSource;

namespace {

constexpr std::uint32_t kEyeW = 32;
constexpr std::uint32_t kEyeH = 24;
constexpr std::uint32_t kTimeoutMs = 200;
constexpr std::size_t kRecordedFrames = 8;

StereoFrame<kEyeW, kEyeH> g_frame;

// A camera under test with the means to provoke each contract case.
class CameraRig {
 public:
  virtual ~CameraRig() = default;
  virtual StereoCamera& camera() = 0;
  virtual void damage_next_frame() = 0;  // the next frame arrives short / truncated
  virtual void unplug() = 0;
  virtual void replug() = 0;  // and let enough time pass for a reopen
  virtual std::size_t frames_before_starving() = 0;
  virtual void starve() = 0;  // no frame will come
};

class V4l2Rig final : public CameraRig {
 public:
  V4l2Rig() {
    sim::SimV4l2Config c;
    c.width_px = 2 * kEyeW;
    c.height_px = kEyeH;
    c.line_padding_bytes = 8;
    device_ = std::make_unique<sim::SimV4l2Device>(c, source_);
    V4l2CameraConfig vc;
    vc.device_path = c.path.c_str();
    vc.width_px = 1280;  // the device adjusts this to its native size
    vc.height_px = 480;
    camera_ = std::make_unique<V4l2StereoCamera>(*device_, clock_, vc);
  }
  StereoCamera& camera() override { return *camera_; }
  void damage_next_frame() override { device_->inject_short_frames(1); }
  void unplug() override { device_->unplug(); }
  void replug() override {
    device_->replug();
    clock_.advance_us(kCameraDefaultReopenIntervalMs * 1000ull);
  }
  std::size_t frames_before_starving() override { return 2; }
  void starve() override { device_->set_auto_produce(false); }

  PatternFrameSource source_;
  ManualClock clock_{1000000};
  std::unique_ptr<sim::SimV4l2Device> device_;
  std::unique_ptr<V4l2StereoCamera> camera_;
};

void write_pgm(const std::string& path, std::uint32_t w, std::uint32_t h, const std::uint8_t* pixels,
               std::size_t keep_bytes = ~std::size_t{0}) {
  std::ofstream f(path, std::ios::binary);
  f << "P5\n" << w << " " << h << "\n255\n";
  const std::size_t n = static_cast<std::size_t>(w) * h;
  f.write(reinterpret_cast<const char*>(pixels),
          static_cast<std::streamsize>(keep_bytes < n ? keep_bytes : n));
}

// Frame i of the recording shows the same pattern as frame i of the simulated V4L2 camera;
// even frames are left/right pairs, odd frames side-by-side images.
class RecordedRig final : public CameraRig {
 public:
  RecordedRig() {
    char tmpl[] = "/tmp/hybridloc_camera_XXXXXX";
    CHECK(mkdtemp(tmpl) != nullptr);
    root_ = tmpl;
    dir_ = root_ + "/rec";
    std::filesystem::create_directory(dir_);
    std::ofstream list(dir_ + "/frames.txt");
    list << "# recorded test frames\n";
    for (std::size_t i = 0; i < kRecordedFrames; ++i) {
      write_frame(i, false);
      if (i % 2 == 0) {
        list << name(i, "L") << " " << name(i, "R") << "\n";
      } else {
        list << "  " << name(i, "S") << "   # side by side\n\n";
      }
    }
    list.close();
    RecordedCameraConfig rc;
    const std::string list_path = dir_ + "/frames.txt";
    rc.frame_list_path = list_path.c_str();
    camera_ = std::make_unique<RecordedStereoCamera>(clock_, rc);
  }
  ~RecordedRig() override { std::filesystem::remove_all(root_); }

  static std::string name(std::size_t i, const char* kind) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "f%02zu_%s.pgm", i, kind);
    return buf;
  }
  void write_frame(std::size_t i, bool truncated) {
    static std::uint8_t left[kEyeW * kEyeH], right[kEyeW * kEyeH], both[2 * kEyeW * kEyeH];
    const std::uint32_t idx = static_cast<std::uint32_t>(i);
    for (std::uint32_t y = 0; y < kEyeH; ++y) {
      for (std::uint32_t x = 0; x < kEyeW; ++x) {
        left[y * kEyeW + x] = PatternFrameSource::left_value(x, y, idx);
        right[y * kEyeW + x] = PatternFrameSource::right_value(x, y, idx);
        both[y * 2 * kEyeW + x] = left[y * kEyeW + x];
        both[y * 2 * kEyeW + kEyeW + x] = right[y * kEyeW + x];
      }
    }
    const std::size_t keep = truncated ? 100 : ~std::size_t{0};
    if (i % 2 == 0) {
      write_pgm(dir_ + "/" + name(i, "L"), kEyeW, kEyeH, left);
      write_pgm(dir_ + "/" + name(i, "R"), kEyeW, kEyeH, right, keep);
    } else {
      write_pgm(dir_ + "/" + name(i, "S"), 2 * kEyeW, kEyeH, both, keep);
    }
  }

  StereoCamera& camera() override { return *camera_; }
  void damage_next_frame() override { write_frame(camera_->next_index(), true); }
  void unplug() override { std::filesystem::rename(dir_, root_ + "/gone"); }
  void replug() override { std::filesystem::rename(root_ + "/gone", dir_); }
  std::size_t frames_before_starving() override { return kRecordedFrames; }
  void starve() override {}

  ManualClock clock_{1000000};
  std::string root_;
  std::string dir_;
  std::unique_ptr<RecordedStereoCamera> camera_;
};

// The frame shows pattern frame `index` exactly.
void check_pattern(const StereoFrameRef& f, std::uint32_t index) {
  LONGS_EQUAL(kEyeW, f.left().width_px());
  LONGS_EQUAL(kEyeH, f.left().height_px());
  LONGS_EQUAL(kEyeW, f.right().width_px());
  for (std::uint32_t y = 0; y < kEyeH; ++y) {
    for (std::uint32_t x = 0; x < kEyeW; ++x) {
      if (f.left().at(x, y) != PatternFrameSource::left_value(x, y, index) ||
          f.right().at(x, y) != PatternFrameSource::right_value(x, y, index)) {
        FAIL("frame pixels differ from the pattern");
      }
    }
  }
}

#define STATUS_EQUAL(expected, actual) LONGS_EQUAL(static_cast<int>(expected), static_cast<int>(actual))

void contract_delivers_frames_in_order(CameraRig& rig) {
  STATUS_EQUAL(Status::kInvalidArgument, rig.camera().capture(g_frame, kTimeoutMs));  // before start
  STATUS_EQUAL(Status::kOk, rig.camera().start());
  for (std::uint32_t i = 0; i < 5; ++i) {
    STATUS_EQUAL(Status::kOk, rig.camera().capture(g_frame, kTimeoutMs));
    LONGS_EQUAL(i, g_frame.sequence);
    check_pattern(g_frame, i);
  }
  LONGS_EQUAL(5, rig.camera().counters().frames);
  STATUS_EQUAL(Status::kInvalidArgument, rig.camera().capture(g_frame, kCameraMaxTimeoutMs + 1));
  rig.camera().stop();
}

void contract_damaged_frame_is_dropped_and_counted(CameraRig& rig) {
  STATUS_EQUAL(Status::kOk, rig.camera().start());
  STATUS_EQUAL(Status::kOk, rig.camera().capture(g_frame, kTimeoutMs));
  rig.damage_next_frame();  // frame 1
  Status s = Status::kTimeout;
  for (int attempt = 0; attempt < 3 && s != Status::kOk; ++attempt)
    s = rig.camera().capture(g_frame, kTimeoutMs);
  STATUS_EQUAL(Status::kOk, s);
  check_pattern(g_frame, 2);  // frame 1 never reached the caller
  LONGS_EQUAL(1, g_frame.sequence);
  const CameraCounters& c = rig.camera().counters();
  LONGS_EQUAL(1, c.short_frames + c.parse_errors);
  LONGS_EQUAL(2, c.frames);
}

void contract_unplug_then_recovery(CameraRig& rig) {
  STATUS_EQUAL(Status::kOk, rig.camera().start());
  STATUS_EQUAL(Status::kOk, rig.camera().capture(g_frame, kTimeoutMs));
  rig.unplug();
  STATUS_EQUAL(Status::kDeviceUnavailable, rig.camera().capture(g_frame, kTimeoutMs));
  STATUS_EQUAL(Status::kDeviceUnavailable, rig.camera().capture(g_frame, kTimeoutMs));
  LONGS_EQUAL(1, rig.camera().counters().unplugs);
  rig.replug();
  Status s = Status::kDeviceUnavailable;
  for (int attempt = 0; attempt < 3 && s != Status::kOk; ++attempt)
    s = rig.camera().capture(g_frame, kTimeoutMs);
  STATUS_EQUAL(Status::kOk, s);
  LONGS_EQUAL(1, g_frame.sequence);  // numbering goes on across the reopen
  LONGS_EQUAL(1, rig.camera().counters().reopens);
  STATUS_EQUAL(Status::kOk, rig.camera().capture(g_frame, kTimeoutMs));
  LONGS_EQUAL(2, g_frame.sequence);
}

void contract_timeout_when_no_frame(CameraRig& rig) {
  STATUS_EQUAL(Status::kOk, rig.camera().start());
  const std::size_t n = rig.frames_before_starving();
  for (std::size_t i = 0; i < n; ++i) STATUS_EQUAL(Status::kOk, rig.camera().capture(g_frame, kTimeoutMs));
  rig.starve();
  STATUS_EQUAL(Status::kTimeout, rig.camera().capture(g_frame, 5));
  STATUS_EQUAL(Status::kTimeout, rig.camera().capture(g_frame, 0));
  LONGS_EQUAL(2, rig.camera().counters().timeouts);
  LONGS_EQUAL(n, rig.camera().counters().frames);
}

void contract_steady_state_capture_allocates_nothing(CameraRig& rig) {
  STATUS_EQUAL(Status::kOk, rig.camera().start());
  STATUS_EQUAL(Status::kOk, rig.camera().capture(g_frame, kTimeoutMs));  // warm-up
  Status worst = Status::kOk;
  test::HeapGuard guard;
  for (int i = 0; i < 6; ++i) {
    const Status s = rig.camera().capture(g_frame, kTimeoutMs);
    if (s != Status::kOk) worst = s;
  }
  LONGS_EQUAL(0, guard.stop());
  STATUS_EQUAL(Status::kOk, worst);
}

void contract_too_small_frame_is_refused(CameraRig& rig) {
  static StereoFrame<8, 8> tiny;
  STATUS_EQUAL(Status::kOk, rig.camera().start());
  STATUS_EQUAL(Status::kBufferTooSmall, rig.camera().capture(tiny, kTimeoutMs));
  LONGS_EQUAL(0, rig.camera().counters().frames);
}

}  // namespace

TEST_GROUP(CameraContractV4l2) {
  std::unique_ptr<V4l2Rig> rig;
  void setup() override {
    rig = std::make_unique<V4l2Rig>();
  }
  void teardown() override {
    rig.reset();
  }
};

TEST(CameraContractV4l2, DeliversFramesWithIncreasingSequence) {
  contract_delivers_frames_in_order(*rig);
}
TEST(CameraContractV4l2, ShortFrameIsDroppedAndCounted) {
  contract_damaged_frame_is_dropped_and_counted(*rig);
}
TEST(CameraContractV4l2, UnplugGivesDeviceUnavailableThenRecovers) {
  contract_unplug_then_recovery(*rig);
}
TEST(CameraContractV4l2, TimesOutWhenNoFrameComes) {
  contract_timeout_when_no_frame(*rig);
}
TEST(CameraContractV4l2, SteadyStateCaptureAllocatesNothing) {
  contract_steady_state_capture_allocates_nothing(*rig);
}
TEST(CameraContractV4l2, RefusesAFrameTooSmall) {
  contract_too_small_frame_is_refused(*rig);
}
// V4L2 only (the recorded camera's reopen goes through std::filesystem in the test rig). Covered:
// the driver detecting the unplug (unmap, close), the reopen (open, format, REQBUFS, QUERYBUF,
// mmap, QBUF, STREAMON) and the first capture after it. The simulated device is single-threaded
// and allocates its buffer pool at construction, so nothing in the window may allocate.
TEST(CameraContractV4l2, UnplugAndReopenAllocateNothing) {
  STATUS_EQUAL(Status::kOk, rig->camera().start());
  STATUS_EQUAL(Status::kOk, rig->camera().capture(g_frame, kTimeoutMs));
  rig->unplug();
  test::HeapGuard guard;
  const Status lost = rig->camera().capture(g_frame, kTimeoutMs);
  rig->replug();
  const Status reopened = rig->camera().capture(g_frame, kTimeoutMs);
  const std::size_t allocations = guard.stop();
  STATUS_EQUAL(Status::kDeviceUnavailable, lost);
  STATUS_EQUAL(Status::kOk, reopened);
  LONGS_EQUAL(1, rig->camera().counters().reopens);
  check_pattern(g_frame, 1);
  LONGS_EQUAL(0, allocations);
}

TEST_GROUP(CameraContractRecorded) {
  std::unique_ptr<RecordedRig> rig;
  void setup() override {
    rig = std::make_unique<RecordedRig>();
  }
  void teardown() override {
    rig.reset();
  }
};

TEST(CameraContractRecorded, DeliversFramesWithIncreasingSequence) {
  contract_delivers_frames_in_order(*rig);
}
TEST(CameraContractRecorded, TruncatedFileIsDroppedAndCounted) {
  contract_damaged_frame_is_dropped_and_counted(*rig);
}
TEST(CameraContractRecorded, MissingFilesGiveDeviceUnavailableThenRecover) {
  contract_unplug_then_recovery(*rig);
}
TEST(CameraContractRecorded, TimesOutAtTheEndOfTheRecording) {
  contract_timeout_when_no_frame(*rig);
}
TEST(CameraContractRecorded, SteadyStateCaptureAllocatesNothing) {
  contract_steady_state_capture_allocates_nothing(*rig);
}
TEST(CameraContractRecorded, RefusesAFrameTooSmall) {
  contract_too_small_frame_is_refused(*rig);
}
