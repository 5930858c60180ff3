// The command interface's answer lines: valid JSON, escaped strings, numbers a client can read, and
// an overflow that is flagged instead of a cut line passing for an answer.
#include "hybridloc/firmware/json_writer.h"

#include <cmath>
#include <string>

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::firmware;

TEST_GROUP(JsonWriter){};

TEST(JsonWriter, ALocalizeAnswerIsOneJsonObject) {
  char buf[512];
  JsonWriter w{Span<char>(buf)};
  w.begin_object();
  w.field("status", "localized");
  w.field("x_mm", 1234.5678, 1);
  w.field("theta_deg", -0.00001, 3);
  w.field_int("ms", 42);
  w.field_bool("converged", true);
  w.begin_array("covariance");
  for (int i = 0; i < 3; ++i) w.number(i * 1.5, 2);
  w.end_array();
  w.begin_array("candidates");
  w.begin_object();
  w.field("node", "living");
  w.end_object();
  w.begin_object();
  w.field("node", "kitchen");
  w.end_object();
  w.end_array();
  w.key("reason");
  w.null();
  w.end_object();
  CHECK_FALSE(w.overflowed());
  STRCMP_EQUAL(
      "{\"status\":\"localized\",\"x_mm\":1234.6,\"theta_deg\":0.000,\"ms\":42,\"converged\":true,"
      "\"covariance\":[0.00,1.50,3.00],\"candidates\":[{\"node\":\"living\"},{\"node\":\"kitchen\"}],"
      "\"reason\":null}",
      w.c_str());
}

TEST(JsonWriter, StringsAreEscapedAndNonFiniteNumbersAreNull) {
  char buf[128];
  JsonWriter w{Span<char>(buf)};
  w.begin_object();
  w.field("reason", "map \"home\"\tcorrupt\n\x01");
  w.field("x_mm", std::nan(""), 1);
  w.field("y_mm", INFINITY, 1);
  w.end_object();
  STRCMP_EQUAL("{\"reason\":\"map \\\"home\\\"\\tcorrupt\\n\\u0001\",\"x_mm\":null,\"y_mm\":null}",
               w.c_str());
}

TEST(JsonWriter, AnAnswerThatDoesNotFitIsFlagged) {
  char buf[16];
  JsonWriter w{Span<char>(buf)};
  w.begin_object();
  w.field("status", "not_localized");
  w.end_object();
  CHECK(w.overflowed());
  CHECK(w.size() < sizeof buf);
  w.reset();
  CHECK_FALSE(w.overflowed());
  w.begin_object();
  w.end_object();
  STRCMP_EQUAL("{}", w.c_str());
}

// Issue 23 item 8: whatever bytes a string holds, the answer is valid UTF-8: each byte that is not
// part of a well-formed sequence is written as U+FFFD.
TEST(JsonWriter, BytesThatAreNotUtf8NeverReachTheAnswer) {
  struct Case {
    const char* in;
    const char* out;
  };
  const Case cases[] = {
      {"\xff\xfe", "\"\xef\xbf\xbd\xef\xbf\xbd\""},                                    // the request
      {"\xc0\xaf", "\"\xef\xbf\xbd\xef\xbf\xbd\""},                                    // overlong '/'
      {"\xe0\x80\xaf", "\"\xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd\""},                    // overlong, 3 bytes
      {"\xed\xa0\x80", "\"\xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd\""},                    // a surrogate
      {"\xf4\x90\x80\x80x", "\"\xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbd\xef\xbf\xbdx\""},  // above U+10FFFF
      {"ab\xe2\x82", "\"ab\xef\xbf\xbd\xef\xbf\xbd\""},                                // cut short
      {"caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80", "\"caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80\""},  // kept
  };
  for (const Case& c : cases) {
    char buf[64];
    JsonWriter w{Span<char>(buf)};
    w.string(c.in);
    CHECK_FALSE(w.overflowed());
    STRCMP_EQUAL(c.out, w.c_str());
  }
  char buf[64];
  JsonWriter w{Span<char>(buf)};
  w.begin_object();
  w.field("\x80key", "unknown command: \xff\xfe");
  w.end_object();
  STRCMP_EQUAL("{\"\xef\xbf\xbdkey\":\"unknown command: \xef\xbf\xbd\xef\xbf\xbd\"}", w.c_str());
}
