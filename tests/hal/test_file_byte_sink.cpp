// FileByteSink over real files in a temporary directory: buffering, the durable boundary, O_EXCL and
// O_NOFOLLOW, and a file-size limit (RLIMIT_FSIZE, set only in a forked child) that cuts the file back
// to its last complete record.
#include "hybridloc/hal/file_byte_sink.h"

#include <signal.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "support/heap_guard.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;

namespace {

long file_size(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) return -1;
  return static_cast<long>(st.st_size);
}

std::vector<std::uint8_t> file_bytes(const std::string& path) {
  std::vector<std::uint8_t> bytes;
  FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return bytes;
  int c = 0;
  while ((c = std::fgetc(f)) != EOF) bytes.push_back(static_cast<std::uint8_t>(c));
  std::fclose(f);
  return bytes;
}

// Record k: `size` bytes, each (k + i) mod 251.
void fill_record(std::uint8_t* out, std::size_t size, std::size_t k) {
  for (std::size_t i = 0; i < size; ++i) out[i] = static_cast<std::uint8_t>((k + i) % 251);
}

bool holds_records(const std::vector<std::uint8_t>& bytes, std::size_t size, std::size_t count) {
  if (bytes.size() != size * count) return false;
  std::vector<std::uint8_t> expected(size);
  for (std::size_t k = 0; k < count; ++k) {
    fill_record(expected.data(), size, k);
    if (std::memcmp(bytes.data() + k * size, expected.data(), size) != 0) return false;
  }
  return true;
}

}  // namespace

TEST_GROUP(FileByteSink) {
  std::string dir;
  std::string path;
  void setup() override {
    char tmpl[] = "/tmp/hybridloc-sink-XXXXXX";
    CHECK(mkdtemp(tmpl) != nullptr);
    dir = tmpl;
    path = dir + "/walk.mcap";
  }
  void teardown() override {
    unlink(path.c_str());
    unlink((dir + "/link.mcap").c_str());
    rmdir(dir.c_str());
  }
};

TEST(FileByteSink, BuffersUntilCommitAndWritesLargeWritesThrough) {
  std::uint8_t buffer[16];
  FileByteSink sink(buffer);
  CHECK(ok(sink.open(path.c_str())));
  CHECK(sink.state() == FileByteSinkState::kOpen);
  std::uint8_t data[40];
  fill_record(data, sizeof data, 0);
  CHECK(ok(sink.write(Span<const std::uint8_t>(data, 10))));
  LONGS_EQUAL(0, file_size(path));  // buffered
  CHECK(ok(sink.write(Span<const std::uint8_t>(data + 10, 10))));
  LONGS_EQUAL(10, file_size(path));  // the first 10 went out to make room
  LONGS_EQUAL(20, sink.bytes_written());
  LONGS_EQUAL(0, sink.bytes_durable());
  CHECK(ok(sink.commit()));
  LONGS_EQUAL(20, file_size(path));
  LONGS_EQUAL(20, sink.bytes_durable());
  CHECK(ok(sink.write(Span<const std::uint8_t>(data + 20, 3))));
  CHECK(ok(sink.write(Span<const std::uint8_t>(data, 17))));  // larger than the buffer: through
  LONGS_EQUAL(40, file_size(path));
  CHECK(ok(sink.write(Span<const std::uint8_t>(data, 5))));
  CHECK(ok(sink.sync()));
  LONGS_EQUAL(45, sink.bytes_durable());
  CHECK(ok(sink.write(Span<const std::uint8_t>(data, 2))));
  CHECK(ok(sink.close()));  // writes the buffer out
  CHECK(sink.state() == FileByteSinkState::kClosed);
  const std::vector<std::uint8_t> bytes = file_bytes(path);
  LONGS_EQUAL(47, bytes.size());
  MEMCMP_EQUAL(data, bytes.data(), 23);
  MEMCMP_EQUAL(data, bytes.data() + 23, 17);
  MEMCMP_EQUAL(data, bytes.data() + 40, 5);
  MEMCMP_EQUAL(data, bytes.data() + 45, 2);
  CHECK(sink.write(Span<const std::uint8_t>(data, 1)) == Status::kIoError);  // closed
  CHECK(sink.close() == Status::kInvalidArgument);
}

TEST(FileByteSink, RefusesAnExistingFileAndASymlink) {
  {
    FileByteSink first({});
    CHECK(ok(first.open(path.c_str())));
    CHECK(first.open(path.c_str()) == Status::kInvalidArgument);  // already open
    CHECK(ok(first.close()));
  }
  FileByteSink again({});
  CHECK(again.open(path.c_str()) == Status::kIoError);
  LONGS_EQUAL(EEXIST, again.error_number());
  STRCMP_EQUAL("File exists", again.reason());
  CHECK(again.state() == FileByteSinkState::kClosed);
  const std::string link = dir + "/link.mcap";
  CHECK(symlink((dir + "/nowhere").c_str(), link.c_str()) == 0);
  FileByteSink through_link({});
  CHECK(through_link.open(link.c_str()) == Status::kIoError);  // O_EXCL: a dangling link is not followed
  LONGS_EQUAL(EEXIST, through_link.error_number());
  LONGS_EQUAL(-1, file_size(dir + "/nowhere"));
  CHECK(through_link.open(nullptr) == Status::kInvalidArgument);
  FileByteSink missing_dir({});
  CHECK(missing_dir.open((dir + "/no/such/dir.mcap").c_str()) == Status::kIoError);
  STRCMP_EQUAL("No such file or directory", missing_dir.reason());
}

TEST(FileByteSink, ReasonsInWords) {
  STRCMP_EQUAL("ok", file_error_reason(0));
  STRCMP_EQUAL("No space left on device", file_error_reason(ENOSPC));
  STRCMP_EQUAL("File too large", file_error_reason(EFBIG));
  STRCMP_EQUAL("Disk quota exceeded", file_error_reason(EDQUOT));
  STRCMP_EQUAL("I/O error", file_error_reason(12345));
  const FileByteSink sink({});
  STRCMP_EQUAL("ok", sink.reason());
  LONGS_EQUAL(0, sink.error_number());
}

TEST(FileByteSink, WritingAllocatesNothing) {
  static std::uint8_t buffer[256];
  FileByteSink sink(buffer);
  std::uint8_t data[100];
  fill_record(data, sizeof data, 0);
  test::HeapGuard guard;
  CHECK(ok(sink.open(path.c_str())));
  for (int k = 0; k < 20; ++k) {
    CHECK(ok(sink.write(data)));
    if (k % 3 == 0) CHECK(ok(sink.commit()));
  }
  CHECK(ok(sink.sync()));
  CHECK(ok(sink.close()));
  LONGS_EQUAL(0, guard.stop());
  LONGS_EQUAL(2000, file_size(path));
}

namespace {

constexpr std::size_t kRecord = 100;
constexpr rlim_t kLimit = 1050;  // ten whole records and half of the eleventh

// In the child: records of kRecord bytes, a commit after each, under RLIMIT_FSIZE kLimit (SIGXFSZ
// ignored so that write(2) returns EFBIG). Exit code 0 when the sink failed as it should; the parent
// checks the file.
int write_until_too_large(const char* path, bool through) {
  struct rlimit limit {};
  limit.rlim_cur = kLimit;
  limit.rlim_max = kLimit;
  if (signal(SIGXFSZ, SIG_IGN) == SIG_ERR || setrlimit(RLIMIT_FSIZE, &limit) != 0) return 10;
  static std::uint8_t buffer[256];
  FileByteSink sink(through ? Span<std::uint8_t>(buffer, 64) : Span<std::uint8_t>(buffer));
  if (!ok(sink.open(path))) return 11;
  std::uint8_t record[kRecord];
  Status failed = Status::kOk;
  std::size_t k = 0;
  for (; k < 20 && ok(failed); ++k) {
    fill_record(record, kRecord, k);
    failed = sink.write(record);
    if (ok(failed)) failed = sink.commit();
  }
  if (failed != Status::kIoError || k != 11) return 12;
  if (sink.error_number() != EFBIG || std::strcmp(sink.reason(), "File too large") != 0) return 13;
  if (sink.state() != FileByteSinkState::kFailed || sink.bytes_durable() != 10 * kRecord) return 14;
  if (sink.write(record) != Status::kIoError || sink.commit() != Status::kIoError) return 15;
  if (sink.close() != Status::kIoError || sink.error_number() != EFBIG) return 16;
  return 0;
}

void check_cut_at_last_record(const std::string& path, bool through) {
  const pid_t pid = fork();
  CHECK(pid >= 0);
  if (pid == 0) _exit(write_until_too_large(path.c_str(), through));
  int status = 0;
  CHECK(waitpid(pid, &status, 0) == pid);
  CHECK(WIFEXITED(status));
  LONGS_EQUAL(0, WEXITSTATUS(status));
  LONGS_EQUAL(10 * kRecord, file_size(path));
  CHECK(holds_records(file_bytes(path), kRecord, 10));
}

}  // namespace

TEST(FileByteSink, AFileSizeLimitCutsTheFileBackToTheLastCommit) {
  check_cut_at_last_record(path, false);  // the buffer's write-out fails in commit()
}

TEST(FileByteSink, AFileSizeLimitCutsBackAWriteThrough) {
  check_cut_at_last_record(path, true);  // records larger than the buffer fail in write()
}
