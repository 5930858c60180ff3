// poll_util (hal/linux/src, private to the Linux drivers): clamped poll timeouts, deadlines rounded
// up, poll_one on a pipe and the errno values that mean "device gone".
#include <errno.h>
#include <poll.h>
#include <unistd.h>

#include <climits>
#include <cstdint>

#include "../../hal/linux/src/poll_util.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc::hal::linux_io;

TEST_GROUP(PollUtil){};

TEST(PollUtil, ClampTimeoutKeepsSmallValuesAndCapsHugeOnesAtIntMax) {
  LONGS_EQUAL(0, clamp_timeout_ms(0));
  LONGS_EQUAL(250, clamp_timeout_ms(250));
  LONGS_EQUAL(INT_MAX, clamp_timeout_ms(static_cast<std::uint64_t>(INT_MAX)));
  // One past INT_MAX would wrap to a negative int, which poll() reads as "wait forever".
  LONGS_EQUAL(INT_MAX, clamp_timeout_ms(static_cast<std::uint64_t>(INT_MAX) + 1u));
  LONGS_EQUAL(INT_MAX, clamp_timeout_ms(0xFFFFFFFFu));  // a uint32_t timeout of ~49.7 days
  LONGS_EQUAL(INT_MAX, clamp_timeout_ms(UINT64_MAX));
}

TEST(PollUtil, RemainingMsRoundsUpAndIsZeroAtOrPastTheDeadline) {
  LONGS_EQUAL(0, remaining_ms(5000, 4000));  // past
  LONGS_EQUAL(0, remaining_ms(5000, 5000));  // now
  LONGS_EQUAL(1, remaining_ms(5000, 5001));  // 1 us left still waits 1 ms, never spins at 0
  LONGS_EQUAL(1, remaining_ms(5000, 6000));
  LONGS_EQUAL(2, remaining_ms(5000, 6001));
  LONGS_EQUAL(1500, remaining_ms(1000000, 2500000));
}

TEST(PollUtil, RemainingMsOfAHugeDeadlineIsClampedNotNegative) {
  const std::uint64_t now_us = 123456789;
  const std::uint64_t thirty_days_us = 30ull * 24 * 3600 * 1000000;  // above INT_MAX ms (~24.8 days)
  LONGS_EQUAL(INT_MAX, remaining_ms(now_us, now_us + thirty_days_us));
  LONGS_EQUAL(INT_MAX, remaining_ms(now_us, now_us + 0xFFFFFFFFull * 1000u));
  LONGS_EQUAL(INT_MAX, remaining_ms(0, UINT64_MAX));  // no overflow in the rounding
}

TEST(PollUtil, PollOneReportsReadyDataAndTimesOut) {
  int fds[2];
  LONGS_EQUAL(0, ::pipe(fds));
  short revents = 0;
  LONGS_EQUAL(0, poll_one(fds[0], POLLIN, 0, &revents));   // empty: timeout at once
  LONGS_EQUAL(0, poll_one(fds[0], POLLIN, -5, &revents));  // negative is 0, not "forever"
  LONGS_EQUAL(0, poll_one(fds[0], POLLIN, 5, &revents));
  const char b = 'x';
  LONGS_EQUAL(1, ::write(fds[1], &b, 1));
  std::uint32_t interrupted = 0;
  LONGS_EQUAL(1, poll_one(fds[0], POLLIN, INT_MAX, &revents, &interrupted));  // ready: returns at once
  CHECK((revents & POLLIN) != 0);
  LONGS_EQUAL(0, interrupted);
  ::close(fds[0]);
  ::close(fds[1]);
}

TEST(PollUtil, DeviceGoneErrnosAreTheUnplugOnes) {
  CHECK(is_device_gone(EIO));
  CHECK(is_device_gone(ENODEV));
  CHECK(is_device_gone(ENXIO));
  CHECK(is_device_gone(ENETDOWN));
  CHECK_FALSE(is_device_gone(EAGAIN));
  CHECK_FALSE(is_device_gone(EINTR));
  CHECK_FALSE(is_device_gone(EINVAL));
  CHECK_FALSE(is_device_gone(0));
}
