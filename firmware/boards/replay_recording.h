// ReplayRecording: the index of an MCAP recording of the robot's walk (docs/recording-format.md, "MCAP
// recordings: the robot's own walk") for the replay board. index() walks the file once with the
// allocation-free reader (hal/mcap_reader.h) and keeps, for every node point or station whose
// NodeMark is in the file (a sweep cut before its mark is dropped), its name, station, the place of its
// /scan and of its views' /hybridloc/features and /pan_tilt/joint_states messages in the file, and each
// view's reached angles. The messages themselves are read on demand (pread) into fixed buffers. All
// storage is in the object, capacities are the named constants below; no heap.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridloc/algo/features.h"
#include "hybridloc/base/span.h"
#include "hybridloc/base/static_vector.h"
#include "hybridloc/base/status.h"
#include "hybridloc/hal/mcap_reader.h"
#include "hybridloc/hal/ros2_cdr_reader.h"

namespace hybridloc::firmware {

inline constexpr std::size_t kReplayMarkCapacity = 256;            // node points and stations
inline constexpr std::size_t kReplayViewCapacity = 4096;           // views of every mark together
inline constexpr std::size_t kReplayNodeNameCapacity = 16;         // bytes of a node name, zero included
inline constexpr std::size_t kReplayRecentScans = 64;              // /scan kept while a mark is recorded
inline constexpr std::size_t kReplayMessageBytes = 1024u * 1024u;  // one message read from the file
inline constexpr std::size_t kReplayReasonCapacity = 256;          // reason(), zero included

struct ReplayView {
  std::uint32_t view = 0;  // its index in the sweep
  double pan_rad = 0.0;    // the reached angles (the JointState's, else the ViewFeatures')
  double tilt_rad = 0.0;
  std::uint64_t features_offset = 0;  // the ViewFeatures message in the file
  std::uint32_t features_size = 0;
  std::uint64_t joints_offset = 0;  // the JointState just before it (size 0: none)
  std::uint32_t joints_size = 0;
};

struct ReplayMarkEntry {
  char node[kReplayNodeNameCapacity] = {};
  std::uint32_t station = 0;
  std::uint64_t stamp_ns = 0;  // the NodeMark's stamp (= its scan's)
  std::uint64_t scan_offset = 0;
  std::uint32_t scan_size = 0;
  std::uint32_t first_view = 0;  // into views()
  std::uint32_t views = 0;
};

// What index() left out, and why (each a count).
struct ReplayIndexCounters {
  std::uint64_t messages = 0;
  std::uint32_t marks_dropped = 0;        // beyond kReplayMarkCapacity
  std::uint32_t views_dropped = 0;        // beyond kReplayViewCapacity
  std::uint32_t marks_without_scan = 0;   // a NodeMark with no /scan before it
  std::uint32_t sweeps_without_mark = 0;  // views of a sweep whose NodeMark never came
  std::uint32_t messages_refused = 0;     // a message that is not what its topic says, or too big
};

class ReplayRecording {
 public:
  // Walks the whole file. kOk when it holds at least one mark (a file cut short keeps the marks before
  // the cut: truncated() and reason() say so); kCapacityExceeded when marks or views did not fit (the
  // ones that did are kept); kParseError (not an MCAP file, corrupt, no mark at all) or kIoError, with
  // reason() saying why.
  Status index(hal::ByteSource& source);

  const char* reason() const { return reason_; }
  bool truncated() const { return truncated_; }
  const ReplayIndexCounters& counters() const { return counters_; }
  std::size_t mark_count() const { return marks_.size(); }
  const ReplayMarkEntry& mark(std::size_t i) const { return marks_[i]; }
  // The mark of `node` at `station`, nullptr when not recorded; *stations gets how many of that node.
  const ReplayMarkEntry* find(const char* node, std::uint32_t station, std::uint32_t* stations) const;
  Span<const ReplayView> views(const ReplayMarkEntry& m) const;

  // The mark's recorded /scan, decoded into the message buffer (valid until the next read_*).
  Status read_scan(const ReplayMarkEntry& m, hal::CdrLaserScan* scan);
  // A view's features in {R} (mm), appended to out; kCapacityExceeded when out filled (what fitted is
  // kept), kProtocolError for a descriptor size that is not kDescriptorDim.
  Status read_features(const ReplayView& v, VectorRef<algo::Feature>& out);

 private:
  struct RecentScan {
    std::uint64_t stamp_ns = 0;
    std::uint64_t offset = 0;
    std::uint32_t size = 0;
  };
  enum class Topic : std::uint8_t { kOther, kScan, kJoints, kFeatures, kNode };

  Status read_message(std::uint64_t offset, std::uint64_t size, Span<const std::uint8_t>* bytes);
  void on_message(const hal::McapRecord& r);
  void on_scan(const hal::McapMessageInfo& m);
  void on_features(const hal::McapMessageInfo& m);
  void on_node(const hal::McapMessageInfo& m);
  void drop_pending();
  bool find_scan(std::uint64_t stamp_ns, RecentScan* out) const;
  Status finish(const hal::McapReader& reader);

  hal::ByteSource* source_ = nullptr;
  StaticVector<ReplayMarkEntry, kReplayMarkCapacity> marks_;
  StaticVector<ReplayView, kReplayViewCapacity> views_;
  ReplayIndexCounters counters_;
  char reason_[kReplayReasonCapacity] = {};
  bool truncated_ = false;

  // While indexing: the last scans, the last JointState, the views of the sweep under way.
  RecentScan recent_[kReplayRecentScans];
  std::size_t recent_count_ = 0;  // scans seen (recent_[count % capacity] is the next slot)
  std::uint64_t joints_offset_ = 0;
  std::uint32_t joints_size_ = 0;
  double joint_pan_rad_ = 0.0, joint_tilt_rad_ = 0.0;
  bool joints_fresh_ = false;
  char pending_node_[kReplayNodeNameCapacity] = {};
  std::uint32_t pending_station_ = 0;
  std::uint32_t pending_first_ = 0;  // views_[pending_first_ ..] belong to the sweep under way
  bool pending_ = false;
  RecentScan pending_scan_;  // the last /scan before the sweep's first view
  bool pending_has_scan_ = false;

  alignas(hal::McapReader) unsigned char reader_storage_[sizeof(hal::McapReader)];  // built in index()
  std::uint8_t message_[kReplayMessageBytes] = {};
};

}  // namespace hybridloc::firmware
