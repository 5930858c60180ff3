#include "mcap_decompress.h"

#include <cstring>

#ifdef HYBRIDLOC_HAVE_ZSTD
#include <zstd.h>
#endif
#ifdef HYBRIDLOC_HAVE_LZ4
#include <lz4frame.h>
#endif

namespace hybridloc::mapping::detail {
namespace {

// The largest chunk the host decompresses (ROS 2 bags: a few MB each).
constexpr std::uint64_t kMaxChunkBytes = std::uint64_t{1} << 30;

#ifdef HYBRIDLOC_HAVE_LZ4
bool lz4_frame(const std::vector<std::uint8_t>& in, std::vector<std::uint8_t>* out) {
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) return false;
  std::size_t in_pos = 0, out_pos = 0;
  bool ok = true;
  while (in_pos < in.size() && ok) {
    std::size_t in_left = in.size() - in_pos;
    std::size_t out_left = out->size() - out_pos;
    const std::size_t r =
        LZ4F_decompress(ctx, out->data() + out_pos, &out_left, in.data() + in_pos, &in_left, nullptr);
    if (LZ4F_isError(r)) ok = false;
    in_pos += in_left;
    out_pos += out_left;
    if (r == 0) break;                                             // the frame is complete
    if (in_left == 0 && out_left == 0) ok = false;                 // no progress
    if (out_pos == out->size() && in_pos < in.size()) ok = false;  // more than said
  }
  LZ4F_freeDecompressionContext(ctx);
  return ok && out_pos == out->size();
}
#endif

}  // namespace

const char* built_in_compressions() {
#if defined(HYBRIDLOC_HAVE_ZSTD) && defined(HYBRIDLOC_HAVE_LZ4)
  return "zstd lz4";
#elif defined(HYBRIDLOC_HAVE_ZSTD)
  return "zstd";
#elif defined(HYBRIDLOC_HAVE_LZ4)
  return "lz4";
#else
  return "";
#endif
}

Result<Span<const std::uint8_t>> HostChunkDecompressor::decompress(const hal::McapChunkInfo& chunk,
                                                                   hal::ByteSource& file) {
  const bool zstd = std::strcmp(chunk.compression, "zstd") == 0;
  const bool lz4 = std::strcmp(chunk.compression, "lz4") == 0;
#ifndef HYBRIDLOC_HAVE_ZSTD
  if (zstd) return Status::kInvalidArgument;
#endif
#ifndef HYBRIDLOC_HAVE_LZ4
  if (lz4) return Status::kInvalidArgument;
#endif
  if (!zstd && !lz4) return Status::kInvalidArgument;
  if (chunk.records_size > kMaxChunkBytes || chunk.uncompressed_size > kMaxChunkBytes) {
    return Status::kCapacityExceeded;
  }
  compressed_.resize(static_cast<std::size_t>(chunk.records_size));
  const Result<std::size_t> n =
      file.read_at(chunk.records_offset, Span<std::uint8_t>(compressed_.data(), compressed_.size()));
  if (!n.ok() || n.value() != compressed_.size()) return Status::kIoError;
  records_.resize(static_cast<std::size_t>(chunk.uncompressed_size));
  bool ok = false;
#ifdef HYBRIDLOC_HAVE_ZSTD
  if (zstd) {
    const std::size_t r =
        ZSTD_decompress(records_.data(), records_.size(), compressed_.data(), compressed_.size());
    ok = ZSTD_isError(r) == 0 && r == records_.size();
  }
#endif
#ifdef HYBRIDLOC_HAVE_LZ4
  if (lz4) ok = lz4_frame(compressed_, &records_);
#endif
  if (!ok) return Status::kProtocolError;
  return Span<const std::uint8_t>(records_.data(), records_.size());
}

}  // namespace hybridloc::mapping::detail
