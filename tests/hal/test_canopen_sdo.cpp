#include "hybridloc/hal/canopen_sdo.h"

#include <cstring>

#include "hybridloc/hal/candump.h"

#include "support/can_text.h"

// CppUTest last: its new/delete macros break standard headers included after it.
#include <CppUTest/TestHarness.h>

using namespace hybridloc;
using namespace hybridloc::hal;
using namespace hybridloc::hal::canopen;

namespace {

using test::notation;

using test::frame;

constexpr std::uint8_t kNode = 5;
constexpr SdoAddress kModes{0x6060, 0};
constexpr SdoAddress kStatusword{0x6041, 0};
constexpr SdoAddress kPosition{0x6064, 0};

}  // namespace

TEST_GROUP(CanopenSdo){};

TEST(CanopenSdo, WriteVectorsForNode5) {
  STRCMP_EQUAL("605#2F60600001000000", notation(sdo_download_request(kNode, kModes, 1, 1)));
  STRCMP_EQUAL("605#23816000204E0000", notation(sdo_download_request(kNode, {0x6081, 0}, 20000, 4)));
  STRCMP_EQUAL("605#237A6000F0D8FFFF",
               notation(sdo_download_request(kNode, {0x607A, 0}, static_cast<std::uint32_t>(-10000), 4)));
  STRCMP_EQUAL("605#2B40600006000000", notation(sdo_download_request(kNode, {0x6040, 0}, 0x0006, 2)));
  STRCMP_EQUAL("605#2B40600007000000", notation(sdo_download_request(kNode, {0x6040, 0}, 0x0007, 2)));
  STRCMP_EQUAL("605#2B4060000F000000", notation(sdo_download_request(kNode, {0x6040, 0}, 0x000F, 2)));
  STRCMP_EQUAL("605#2B4060001F000000", notation(sdo_download_request(kNode, {0x6040, 0}, 0x001F, 2)));
  STRCMP_EQUAL("605#2B40600080000000", notation(sdo_download_request(kNode, {0x6040, 0}, 0x0080, 2)));
  STRCMP_EQUAL("605#2712345601020300", notation(sdo_download_request(kNode, {0x3412, 0x56}, 0xAA030201, 3)));
}

TEST(CanopenSdo, WriteAckDecodes) {
  const Result<SdoResponse> r = decode_sdo_response(frame("585#6060600000000000"), kNode);
  CHECK(r.ok());
  CHECK(r->kind == SdoResponseKind::kDownloadAck);
  CHECK(sdo_matches(r.value(), kModes));
}

TEST(CanopenSdo, ReadVectorsForNode5) {
  STRCMP_EQUAL("605#4041600000000000", notation(sdo_upload_request(kNode, kStatusword)));
  STRCMP_EQUAL("605#4064600000000000", notation(sdo_upload_request(kNode, kPosition)));
  const Result<SdoResponse> sw = decode_sdo_response(frame("585#4B41600037060000"), kNode);
  CHECK(sw.ok());
  CHECK(sw->kind == SdoResponseKind::kUploadData);
  LONGS_EQUAL(0x0637, sw->value);
  LONGS_EQUAL(2, sw->size_bytes);
  CHECK(sdo_matches(sw.value(), kStatusword));
  const Result<SdoResponse> pos = decode_sdo_response(frame("585#4364600040E20100"), kNode);
  CHECK(pos.ok());
  LONGS_EQUAL(123456, pos->value);
  LONGS_EQUAL(4, pos->size_bytes);
}

TEST(CanopenSdo, UploadSizesFromTheCommandByte) {
  LONGS_EQUAL(0xFF, decode_sdo_response(frame("585#4F606000FFAAAAAA"), kNode)->value);
  LONGS_EQUAL(1, decode_sdo_response(frame("585#4F606000FFAAAAAA"), kNode)->size_bytes);
  LONGS_EQUAL(0x030201, decode_sdo_response(frame("585#4700200001020399"), kNode)->value);
  LONGS_EQUAL(3, decode_sdo_response(frame("585#4700200001020399"), kNode)->size_bytes);
}

TEST(CanopenSdo, ExpeditedWithoutSizeMeansFourBytes) {
  const Result<SdoResponse> r = decode_sdo_response(frame("585#4241600037060000"), kNode);
  CHECK(r.ok());
  LONGS_EQUAL(4, r->size_bytes);
  LONGS_EQUAL(0x00000637, r->value);
}

TEST(CanopenSdo, ShortRepliesCarryingTheNeededBytesAreAccepted) {
  const Result<SdoResponse> one = decode_sdo_response(frame("585#4F606000FF"), kNode);  // DLC 5
  CHECK(one.ok());
  LONGS_EQUAL(0xFF, one->value);
  LONGS_EQUAL(1, one->size_bytes);
  const Result<SdoResponse> two = decode_sdo_response(frame("585#4B4160003706"), kNode);  // DLC 6
  CHECK(two.ok());
  LONGS_EQUAL(0x0637, two->value);
  CHECK(decode_sdo_response(frame("585#60606000"), kNode)->kind == SdoResponseKind::kDownloadAck);  // DLC 4
  const Result<SdoResponse> e = decode_sdo_response(frame("585#424160003706"), kNode);  // e, no s, DLC 6
  CHECK(e.ok());
  LONGS_EQUAL(2, e->size_bytes);
}

TEST(CanopenSdo, ShortRepliesMissingBytesAreRejected) {
  CHECK(decode_sdo_response(frame("585#4B41600037"), kNode).status() ==
        Status::kProtocolError);  // 2 bytes, 1 sent
  CHECK(decode_sdo_response(frame("585#606060"), kNode).status() == Status::kProtocolError);
  CHECK(decode_sdo_response(frame("585#80996000000002"), kNode).status() ==
        Status::kProtocolError);                                                                // abort DLC 7
  CHECK(decode_sdo_response(frame("585#42416000"), kNode).status() == Status::kProtocolError);  // e, no data
}

TEST(CanopenSdo, OtherFramesAreNotResponses) {
  CHECK(decode_sdo_response(frame("586#4B41600037060000"), kNode).status() ==
        Status::kProtocolError);  // node 6
  CHECK(decode_sdo_response(frame("605#4B41600037060000"), kNode).status() ==
        Status::kProtocolError);  // request
  CHECK(decode_sdo_response(frame("585#4141600004000000"), kNode).status() ==
        Status::kProtocolError);  // segmented
  CHECK(decode_sdo_response(frame("585#2041600000000000"), kNode).status() == Status::kProtocolError);
  CHECK(decode_sdo_response(frame("585#5B41600037060000"), kNode).status() ==
        Status::kProtocolError);  // bit 4
  CHECK(decode_sdo_response(frame("00000585#4B41600037060000"), kNode).status() == Status::kProtocolError);
}

TEST(CanopenSdo, IndexAndSubindexMismatchAreDetected) {
  const SdoResponse r = decode_sdo_response(frame("585#4B41600037060000"), kNode).value();
  CHECK_FALSE(sdo_matches(r, kPosition));
  CHECK_FALSE(sdo_matches(r, SdoAddress{0x6041, 1}));
  CHECK(sdo_matches(r, kStatusword));
}

TEST(CanopenSdo, AbortVectorDecodesWithText) {
  const Result<SdoResponse> r = decode_sdo_response(frame("585#8099600000000206"), kNode);
  CHECK(r.ok());
  CHECK(r->kind == SdoResponseKind::kAbort);
  LONGS_EQUAL(0x6099, r->address.index);
  LONGS_EQUAL(0, r->address.subindex);
  LONGS_EQUAL(0x06020000, r->abort_code);
  STRCMP_EQUAL("object does not exist in the object dictionary", sdo_abort_text(r->abort_code));
  STRCMP_EQUAL("585#8099600000000206",
               notation(sdo_abort_frame(kNode, {0x6099, 0}, 0x06020000, SdoDirection::kServerToClient)));
  STRCMP_EQUAL("605#8041600000000405", notation(sdo_abort_frame(kNode, kStatusword, kSdoAbortTimeout,
                                                                SdoDirection::kClientToServer)));
}

TEST(CanopenSdo, AbortTexts) {
  STRCMP_EQUAL("SDO protocol timed out", sdo_abort_text(0x05040000));
  STRCMP_EQUAL("attempt to write a read-only object", sdo_abort_text(0x06010002));
  STRCMP_EQUAL("data type does not match, length of service parameter does not match",
               sdo_abort_text(0x06070010));
  STRCMP_EQUAL("subindex does not exist", sdo_abort_text(0x06090011));
  STRCMP_EQUAL("invalid value for parameter", sdo_abort_text(0x06090030));
  STRCMP_EQUAL("value of parameter written too high", sdo_abort_text(0x06090031));
  STRCMP_EQUAL("value of parameter written too low", sdo_abort_text(0x06090032));
  STRCMP_EQUAL("general error", sdo_abort_text(0x08000000));
  STRCMP_EQUAL("data cannot be transferred or stored because of the present device state",
               sdo_abort_text(0x08000022));
  STRCMP_EQUAL("unknown abort code", sdo_abort_text(0x12345678));
}

TEST(CanopenSdo, BadRequestsAreNotMade) {
  CHECK(sdo_download_request(kNode, kModes, 1, 0).status() == Status::kInvalidArgument);
  CHECK(sdo_download_request(kNode, kModes, 1, 5).status() == Status::kInvalidArgument);
  CHECK(sdo_download_request(0, kModes, 1, 1).status() == Status::kInvalidArgument);
  CHECK(sdo_upload_request(128, kModes).status() == Status::kInvalidArgument);
}

TEST(CanopenSdo, ServerSideDecodesRequestsAndAnswers) {
  const Result<SdoRequest> w = decode_sdo_request(frame("605#2F60600001000000"), kNode);
  CHECK(w.ok());
  CHECK(w->kind == SdoRequestKind::kDownload);
  CHECK(w->address == kModes);
  LONGS_EQUAL(1, w->value);
  LONGS_EQUAL(1, w->size_bytes);
  const Result<SdoRequest> w4 = decode_sdo_request(frame("605#237A6000F0D8FFFF"), kNode);
  LONGS_EQUAL(0xFFFFD8F0, w4->value);
  const Result<SdoRequest> r = decode_sdo_request(frame("605#4041600000000000"), kNode);
  CHECK(r.ok());
  CHECK(r->kind == SdoRequestKind::kUpload);
  CHECK(r->address == kStatusword);
  const Result<SdoRequest> a = decode_sdo_request(frame("605#8041600000000405"), kNode);
  CHECK(a->kind == SdoRequestKind::kAbort);
  LONGS_EQUAL(kSdoAbortTimeout, a->abort_code);
  CHECK(decode_sdo_request(frame("585#4041600000000000"), kNode).status() == Status::kProtocolError);
  CHECK(decode_sdo_request(frame("605#2160600004000000"), kNode).status() ==
        Status::kProtocolError);  // segmented

  STRCMP_EQUAL("585#6060600000000000", notation(sdo_download_ack(kNode, kModes)));
  STRCMP_EQUAL("585#4B41600037060000", notation(sdo_upload_response(kNode, kStatusword, 0x0637, 2)));
  STRCMP_EQUAL("585#4364600040E20100", notation(sdo_upload_response(kNode, kPosition, 123456, 4)));
  CHECK(sdo_upload_response(kNode, kPosition, 0, 0).status() == Status::kInvalidArgument);
}
