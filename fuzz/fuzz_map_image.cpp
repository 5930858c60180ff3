// The map image decoder (algo/map_image.h): arbitrary bytes decode or are refused with a
// reason and leave the map cleared; a decoded map fits this build's capacities, is
// finalized, and re-encodes to an image that decodes to the same map. The first input
// byte picks the mode: odd bytes have their CRCs resealed before decoding, so mutations
// reach the checks behind the CRCs (counts, capacities, labels, indices, non-finite values).
#include <cstring>

#include "fuzz_util.h"
#include "hybridloc/algo/map_image.h"
#include "support/map_compare.h"

using namespace hybridloc;
using namespace hybridloc::algo;

namespace {
constexpr std::size_t kMaxInput = 1 << 20;
Map g_map;  // megabytes: static storage
Map g_again;
MapImageDecoder g_decoder;
std::uint8_t g_input[kMaxInput];
std::uint8_t g_encoded[4 << 20];  // the largest map this build holds is about 2.8 MB
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0 || size - 1 > kMaxInput) return 0;
  const bool reseal = (data[0] & 1) != 0;
  const std::size_t n = size - 1;
  std::memcpy(g_input, data + 1, n);
  if (reseal) (void)seal_map_image(Span<std::uint8_t>(g_input, n));  // may refuse: then decode raw bytes
  const Status s = g_decoder.decode(Span<const std::uint8_t>(g_input, n), &g_map);
  if (s != Status::kOk) {
    fuzz::require(g_decoder.reason()[0] != '\0');
    fuzz::require(g_map.node_count() == 0 && !g_map.finalized());
    return 0;
  }
  fuzz::require(g_decoder.reason()[0] == '\0');
  fuzz::require(g_map.finalized());
  fuzz::require(g_map.node_count() >= 1 && g_map.node_count() <= kMaxNodes);
  fuzz::require(g_map.object_count() <= kMaxObjects && g_map.features().size() <= kMaxMapFeatures);
  fuzz::require(g_map.edges().size() <= kMaxEdges);
  fuzz::require(g_decoder.info().nodes == g_map.node_count());
  std::size_t written = 0;
  fuzz::require(encode_map_image(g_map, Span<std::uint8_t>(g_encoded, sizeof g_encoded), &written) ==
                Status::kOk);
  fuzz::require(written == map_image_bytes(g_map));
  fuzz::require(g_decoder.decode(Span<const std::uint8_t>(g_encoded, written), &g_again) == Status::kOk);
  fuzz::require(test::map_difference(g_map, g_again)[0] == '\0');
  return 0;
}
