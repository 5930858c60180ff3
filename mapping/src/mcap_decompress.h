// The host's chunk decompressor for hal::McapReader: zstd and lz4 (the LZ4 frame format, as MCAP
// writes it) when the build found libzstd / liblz4 (HYBRIDLOC_HAVE_ZSTD, HYBRIDLOC_HAVE_LZ4); any other
// compression, or one not built in, is refused (the reader then skips the chunk by name). Private to
// the mapping layer.
#pragma once

#include <cstdint>
#include <vector>

#include "hybridloc/hal/mcap_reader.h"

namespace hybridloc::mapping::detail {

class HostChunkDecompressor final : public hal::McapChunkDecompressor {
 public:
  Result<Span<const std::uint8_t>> decompress(const hal::McapChunkInfo& chunk,
                                              hal::ByteSource& file) override;

 private:
  std::vector<std::uint8_t> compressed_;
  std::vector<std::uint8_t> records_;
};

// The compressions built in ("zstd lz4", "zstd", ... or "").
const char* built_in_compressions();

}  // namespace hybridloc::mapping::detail
