// The command channel's line framing (firmware/app/line_framer.h, shared by --stdio and every socket
// client) and the socket's peer check (socket_server.h): what a client sees, whatever the chunking.
#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "hybridloc/algo/rng.h"
#include "hybridloc/firmware/json_request.h"
#include "line_framer.h"
#include "socket_server.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::firmware;

namespace {

constexpr std::size_t kCap = 2 * (kRequestMaxBytes + 2);
char g_buffer[kCap];

// What the framer made of a stream: "L<bytes>" for a line, "T" for a too-long line.
std::vector<std::string> frame(const std::string& input, const std::vector<std::size_t>& chunks) {
  LineFramer f(g_buffer, sizeof g_buffer, kRequestMaxBytes);
  std::vector<std::string> out;
  std::size_t at = 0, k = 0;
  for (;;) {
    const char* line = nullptr;
    std::size_t size = 0;
    const LineFramer::Next n = f.next(&line, &size);
    if (n == LineFramer::Next::kLine) out.push_back("L" + std::string(line, size));
    if (n == LineFramer::Next::kTooLong) out.push_back("T");
    if (n == LineFramer::Next::kEnd) return out;
    if (n != LineFramer::Next::kNeedMore) continue;
    if (at == input.size()) {
      f.finish();
      continue;
    }
    std::size_t room = 0;
    char* dst = f.space(&room);
    CHECK(room > 0);
    std::size_t want = chunks.empty() ? input.size() : chunks[k++ % chunks.size()];
    want = std::min({want, room, input.size() - at});
    std::memcpy(dst, input.data() + at, want);
    f.commit(want);
    at += want;
  }
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v)
    s += (x.size() > 40 ? x.substr(0, 1) + std::to_string(x.size() - 1) : x) + "|";
  return s;
}

}  // namespace

TEST_GROUP(LineChannel){};

TEST(LineChannel, ALineIsJudgedTheSameHoweverItsBytesArrive) {
  const std::string exact(kRequestMaxBytes, 'a');
  const std::string over(kRequestMaxBytes + 1, 'b');
  const std::string input = exact + "\r\n" + "{\"cmd\":\"health\"}\r\n" + over + "\r\n" + exact + "\n" +
                            over + "\n" + std::string(3 * kRequestMaxBytes, 'c') + "\r\n" + "x\r" + "\n" +
                            exact + "\r";
  const std::vector<std::string> expected = {
      "L" + exact, "L{\"cmd\":\"health\"}", "T", "L" + exact, "T", "T", "Lx", "L" + exact};
  STRCMP_EQUAL(join(expected).c_str(), join(frame(input, {})).c_str());   // in one read
  STRCMP_EQUAL(join(expected).c_str(), join(frame(input, {1})).c_str());  // byte by byte
  for (std::size_t split = 1; split < kRequestMaxBytes + 8; ++split) {    // two reads, CR and LF apart
    STRCMP_EQUAL(join(expected).c_str(), join(frame(input, {split, kCap})).c_str());
  }
  algo::Rng rng(20261222);
  for (int trial = 0; trial < 200; ++trial) {  // random chunks
    std::vector<std::size_t> chunks;
    for (int i = 0; i < 16; ++i)
      chunks.push_back(1 + static_cast<std::size_t>(rng.uniform(0.0, 1.0) * 1500.0));
    STRCMP_EQUAL(join(expected).c_str(), join(frame(input, chunks)).c_str());
  }
}

TEST(LineChannel, ARequestOfTheLimitWithCrlfIsAcceptedAndOneByteMoreIsRefused) {
  const std::string exact(kRequestMaxBytes, 'a');
  STRCMP_EQUAL(join({"L" + exact}).c_str(), join(frame(exact + "\r\n", {kRequestMaxBytes + 1, 1})).c_str());
  STRCMP_EQUAL("T|", join(frame(exact + "a\r\n", {kRequestMaxBytes + 1, 1})).c_str());
  STRCMP_EQUAL("T|", join(frame(exact + "a", {})).c_str());  // no final newline
}

TEST(LineChannel, AnUnfinishedLineIsPartialAndAWholeOneIsReady) {
  LineFramer f(g_buffer, sizeof g_buffer, kRequestMaxBytes);
  CHECK_FALSE(f.partial());
  std::size_t room = 0;
  std::memcpy(f.space(&room), "{\"cmd\"", 6);
  f.commit(6);
  CHECK(f.partial());
  CHECK_FALSE(f.ready());
  std::memcpy(f.space(&room), ":\"health\"}\n", 12);
  f.commit(12);
  CHECK_FALSE(f.partial());
  CHECK(f.ready());
}

TEST(LineChannel, TheSocketLetsInItsOwnerAndTheGroupOnlyWhenTheModeSaysSo) {
  PeerPolicy p;
  p.owner_uid = 1000;
  p.group_gid = 50;
  p.mode = 0600;
  PeerIdentity nobody;
  nobody.uid = 65534;
  nobody.gid = 65534;
  PeerIdentity owner;
  owner.uid = 1000;
  owner.gid = 1000;
  PeerIdentity root;
  PeerIdentity member;  // group 50 as a supplementary group
  member.uid = 1001;
  member.gid = 1001;
  const gid_t groups[] = {20, 50};
  member.groups = groups;
  member.group_count = 2;
  CHECK(peer_allowed(p, owner));
  CHECK(peer_allowed(p, root));
  CHECK_FALSE(peer_allowed(p, nobody));
  CHECK_FALSE(peer_allowed(p, member));
  p.mode = 0660;
  CHECK(peer_allowed(p, member));
  CHECK_FALSE(peer_allowed(p, nobody));
  p.mode = 0640;  // the group may read but not write: connecting needs write
  CHECK_FALSE(peer_allowed(p, member));
  p.mode = 0666;
  CHECK(peer_allowed(p, nobody));
}

TEST(LineChannel, APeersSupplementaryGroupsAreReadFromProcStatus) {
  const char text[] = "Name:\tx\nUid:\t1\t1\t1\t1\nGroups:\t4 24 27 1000 \nNSpid:\t9\n";
  gid_t g[8];
  LONGS_EQUAL(4, parse_status_groups(text, sizeof text - 1, g, 8));
  LONGS_EQUAL(4, g[0]);
  LONGS_EQUAL(1000, g[3]);
  LONGS_EQUAL(2, parse_status_groups(text, sizeof text - 1, g, 2));  // no more than it holds
  const char none[] = "Name:\tx\nGroups:\t\nNSpid:\t9\n";
  LONGS_EQUAL(0, parse_status_groups(none, sizeof none - 1, g, 8));
}
