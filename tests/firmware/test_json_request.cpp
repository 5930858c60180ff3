// The command interface's request lines: what a client may send, and the named refusals of what
// it may not.
#include "hybridloc/firmware/json_request.h"

#include <cstring>
#include <string>

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::firmware;

namespace {
JsonRequest g_request;

Status parse(const std::string& line) {
  return g_request.parse(Span<const char>(line.data(), line.size()));
}
}  // namespace

TEST_GROUP(JsonRequest){};

TEST(JsonRequest, ALocalizeRequestNamesItsCommand) {
  CHECK(parse("{\"cmd\":\"localize\"}") == Status::kOk);
  STRCMP_EQUAL("localize", g_request.string("cmd"));
  LONGS_EQUAL(1, g_request.size());
}

TEST(JsonRequest, SimPlaceCarriesItsNumbers) {
  CHECK(parse(" { \"cmd\" : \"sim_place\", \"x_mm\": 1250.5, \"y_mm\":-3e2, \"theta_deg\": 90 }\r") ==
        Status::kOk);
  double x = 0, y = 0, t = 0;
  CHECK(g_request.number("x_mm", &x) == Status::kOk);
  CHECK(g_request.number("y_mm", &y) == Status::kOk);
  CHECK(g_request.number("theta_deg", &t) == Status::kOk);
  DOUBLES_EQUAL(1250.5, x, 0.0);
  DOUBLES_EQUAL(-300.0, y, 1e-12);
  DOUBLES_EQUAL(90.0, t, 0.0);
  CHECK(g_request.number("z_mm", &x) == Status::kEmptyInput);
  CHECK(g_request.number("cmd", &x) == Status::kInvalidArgument);
}

TEST(JsonRequest, EscapesAreUnescaped) {
  CHECK(parse("{\"cmd\":\"a\\\"b\\\\c\\n\\u00e9\\ud83d\\ude00\"}") == Status::kOk);
  STRCMP_EQUAL("a\"b\\c\n\xc3\xa9\xf0\x9f\x98\x80", g_request.string("cmd"));
}

TEST(JsonRequest, OtherValueKindsAreKept) {
  CHECK(parse("{\"verbose\":true,\"quiet\":false,\"x\":null,\"cmd\":\"health\"}") == Status::kOk);
  CHECK(g_request.find("verbose")->kind == JsonValueKind::kBool);
  CHECK(g_request.find("verbose")->boolean);
  CHECK(g_request.find("x")->kind == JsonValueKind::kNull);
  POINTERS_EQUAL(nullptr, g_request.string("verbose"));
  CHECK(parse("{}") == Status::kOk);
  LONGS_EQUAL(0, g_request.size());
}

TEST(JsonRequest, WhatIsNotOneFlatObjectIsRefusedWithAReason) {
  struct Case {
    const char* line;
    Status status;
    const char* reason;
  };
  const Case cases[] = {
      {"", Status::kParseError, "a request is one JSON object, {...}"},
      {"localize", Status::kParseError, "a request is one JSON object, {...}"},
      {"[\"localize\"]", Status::kParseError, "a request is one JSON object, {...}"},
      {"{\"cmd\":\"localize\"", Status::kParseError, "expected ',' or '}'"},
      {"{\"cmd\":\"localize\"}}", Status::kParseError, "bytes after the object"},
      {"{\"cmd\":\"localize\"} {\"cmd\":\"stop\"}", Status::kParseError, "bytes after the object"},
      {"{\"cmd\" \"localize\"}", Status::kParseError, "expected ':' after a key"},
      {"{cmd:\"localize\"}", Status::kParseError, "expected a string"},
      {"{\"cmd\":\"loc", Status::kParseError, "unterminated string"},
      {"{\"cmd\":\"a\\qb\"}", Status::kParseError, "bad escape in a string"},
      {"{\"cmd\":\"\\u12\"}", Status::kParseError, "bad \\u escape"},
      {"{\"cmd\":\"\\ud800\"}", Status::kParseError, "lone surrogate in \\u escape"},
      {"{\"cmd\":\"\\u0000\"}", Status::kParseError, "NUL in a string"},
      {"{\"a\":{\"b\":1}}", Status::kParseError, "nested values are not accepted"},
      {"{\"a\":[1,2]}", Status::kParseError, "nested values are not accepted"},
      {"{\"a\":1,\"a\":2}", Status::kParseError, "duplicate key"},
      {"{\"x\":01}", Status::kParseError, "bad number (leading zero)"},
      {"{\"x\":0x10}", Status::kParseError, "expected ',' or '}'"},
      {"{\"x\":+1}", Status::kParseError, "expected a value"},
      {"{\"x\":1.}", Status::kParseError, "bad number"},
      {"{\"x\":1e999}", Status::kParseError, "number out of range"},
      {"{\"x\":NaN}", Status::kParseError, "expected a value"},
      {"{\"x\":tru}", Status::kParseError, "expected a value"},
  };
  for (const Case& c : cases) {
    const Status s = parse(c.line);
    CHECK_TEXT(s == c.status, c.line);
    STRCMP_EQUAL_TEXT(c.reason, g_request.reason(), c.line);
    LONGS_EQUAL_TEXT(0, g_request.size(), c.line);
  }
  // A control character inside a string, and a NUL byte in the line.
  const std::string ctl = std::string("{\"cmd\":\"a") + '\x01' + "\"}";
  CHECK(parse(ctl) == Status::kParseError);
  STRCMP_EQUAL("control character in a string", g_request.reason());
  const std::string nul = std::string("{\"cmd\":\"localize\"}") + '\0';
  CHECK(parse(nul) == Status::kParseError);
}

TEST(JsonRequest, LimitsAreNamed) {
  CHECK(parse("{\"cmd\":\"" + std::string(kRequestMaxBytes, 'a') + "\"}") == Status::kCapacityExceeded);
  STRCMP_EQUAL("request line too long", g_request.reason());
  CHECK(parse("{\"" + std::string(kRequestKeyCapacity, 'k') + "\":1}") == Status::kCapacityExceeded);
  STRCMP_EQUAL("key too long", g_request.reason());
  CHECK(parse("{\"cmd\":\"" + std::string(kRequestValueCapacity, 'v') + "\"}") == Status::kCapacityExceeded);
  STRCMP_EQUAL("string value too long", g_request.reason());
  std::string many = "{";
  for (std::size_t k = 0; k <= kRequestMaxFields; ++k)
    many += (k ? ",\"k" : "\"k") + std::to_string(k) + "\":1";
  many += "}";
  CHECK(parse(many) == Status::kCapacityExceeded);
  STRCMP_EQUAL("too many fields", g_request.reason());
  // The longest key and value that fit are accepted.
  CHECK(parse("{\"" + std::string(kRequestKeyCapacity - 1, 'k') + "\":\"" +
              std::string(kRequestValueCapacity - 1, 'v') + "\"}") == Status::kOk);
}

// Issue 23 item 10: numbers are parsed by value, not by the size of their exponent.
TEST(JsonRequest, ZeroWithAHugeExponentIsZero) {
  double v = 1.0;
  CHECK(parse("{\"x_mm\":0e999}") == Status::kOk);
  CHECK(g_request.number("x_mm", &v) == Status::kOk);
  DOUBLES_EQUAL(0.0, v, 0.0);
  for (const char* zero : {"-0", "0.0e-999", "-0.000E+99999", "0e0"}) {
    v = 1.0;
    CHECK_TEXT(parse(std::string("{\"x_mm\":") + zero + "}") == Status::kOk, zero);
    CHECK(g_request.number("x_mm", &v) == Status::kOk);
    DOUBLES_EQUAL(0.0, v, 0.0);
  }
  // Out of range stays out of range; tiny stays tiny, huge mantissas with negative exponents are fine.
  CHECK(parse("{\"x_mm\":1e999}") == Status::kParseError);
  STRCMP_EQUAL("number out of range", g_request.reason());
  CHECK(parse("{\"x_mm\":-1e309}") == Status::kParseError);
  CHECK(parse("{\"x_mm\":1e-999}") == Status::kOk);
  CHECK(g_request.number("x_mm", &v) == Status::kOk);
  DOUBLES_EQUAL(0.0, v, 0.0);
  CHECK(parse("{\"x_mm\":" + std::string(200, '9') + "e-197}") == Status::kOk);
  CHECK(g_request.number("x_mm", &v) == Status::kOk);
  DOUBLES_EQUAL(1000.0, v, 1e-9);
  CHECK(parse("{\"x_mm\":0." + std::string(300, '0') + "12e302}") == Status::kOk);
  CHECK(g_request.number("x_mm", &v) == Status::kOk);
  DOUBLES_EQUAL(12.0, v, 1e-12);
}

// Issue 23 item 8: a request string that is not UTF-8 is refused by name (never echoed back).
TEST(JsonRequest, AStringThatIsNotUtf8IsRefusedByName) {
  for (const char* bad : {"\xff\xfe", "\xc0\xaf", "\xe0\x80\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80",
                          "a\xe2\x82", "\x80", "\xf0\x9f\x98"}) {
    CHECK_TEXT(parse(std::string("{\"cmd\":\"") + bad + "\"}") == Status::kParseError, bad);
    STRCMP_EQUAL("a string that is not UTF-8", g_request.reason());
    CHECK(parse(std::string("{\"") + bad + "\":1}") == Status::kParseError);
  }
  CHECK(parse("{\"cmd\":\"caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80\"}") == Status::kOk);
  STRCMP_EQUAL("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80", g_request.string("cmd"));
  // A multi-byte character that does not fit is a capacity refusal, never half a character.
  CHECK(parse("{\"cmd\":\"" + std::string(kRequestValueCapacity - 2, 'v') + "\xc3\xa9\"}") ==
        Status::kCapacityExceeded);
}
