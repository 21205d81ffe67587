// MCAP chunk decompression: the one file that calls libzstd and liblz4.
// MCAP's "zstd" chunks are zstd frames and its "lz4" chunks LZ4 frames
// (lz4frame.h, not raw blocks); both declare or imply the uncompressed size,
// which the chunk record states too and is checked.
#include <lz4frame.h>
#include <zstd.h>

#include <memory>
#include <string>

#include "ident/bag/storage.h"

namespace cleggtune::bag {
namespace {

struct ZstdDCtxDeleter {
  void operator()(ZSTD_DCtx* c) const { ZSTD_freeDCtx(c); }
};
struct Lz4DCtxDeleter {
  void operator()(LZ4F_dctx* c) const { LZ4F_freeDecompressionContext(c); }
};

bool Zstd(const std::uint8_t* data, std::size_t size, std::size_t expected, std::vector<std::uint8_t>* out,
          std::string* error) {
  std::unique_ptr<ZSTD_DCtx, ZstdDCtxDeleter> ctx(ZSTD_createDCtx());
  if (!ctx) {
    *error = "ZSTD_createDCtx failed";
    return false;
  }
  out->resize(expected);
  const std::size_t n = ZSTD_decompressDCtx(ctx.get(), out->data(), out->size(), data, size);
  if (ZSTD_isError(n)) {
    *error = std::string("ZSTD_decompressDCtx: ") + ZSTD_getErrorName(n);
    return false;
  }
  if (n != expected) {
    *error = "zstd chunk holds " + std::to_string(n) + " bytes, the chunk record says " + std::to_string(expected);
    return false;
  }
  return true;
}

bool Lz4(const std::uint8_t* data, std::size_t size, std::size_t expected, std::vector<std::uint8_t>* out,
         std::string* error) {
  LZ4F_dctx* raw = nullptr;
  const LZ4F_errorCode_t created = LZ4F_createDecompressionContext(&raw, LZ4F_VERSION);
  std::unique_ptr<LZ4F_dctx, Lz4DCtxDeleter> ctx(raw);
  if (LZ4F_isError(created)) {
    *error = std::string("LZ4F_createDecompressionContext: ") + LZ4F_getErrorName(created);
    return false;
  }
  out->resize(expected);
  std::size_t in_pos = 0, out_pos = 0;
  while (true) {
    std::size_t in_n = size - in_pos, out_n = out->size() - out_pos;
    const std::size_t hint = LZ4F_decompress(ctx.get(), out->data() + out_pos, &out_n, data + in_pos, &in_n, nullptr);
    if (LZ4F_isError(hint)) {
      *error = std::string("LZ4F_decompress: ") + LZ4F_getErrorName(hint);
      return false;
    }
    in_pos += in_n;
    out_pos += out_n;
    if (hint == 0) break;  // the frame is complete
    if (in_n == 0 && out_n == 0) {
      *error = in_pos >= size ? "lz4 frame ends early (truncated chunk)"
                              : "lz4 chunk holds more than the " + std::to_string(expected) + " bytes the record says";
      return false;
    }
  }
  if (out_pos != expected) {
    *error = "lz4 chunk holds " + std::to_string(out_pos) + " bytes, the chunk record says " + std::to_string(expected);
    return false;
  }
  return true;
}

}  // namespace

bool DecompressChunk(const std::string& compression, const std::uint8_t* data, std::size_t size,
                     std::size_t uncompressed_size, std::vector<std::uint8_t>* out, std::string* error) {
  if (compression.empty()) {
    if (size != uncompressed_size) {
      *error = "uncompressed chunk of " + std::to_string(size) + " bytes, the record says " +
               std::to_string(uncompressed_size);
      return false;
    }
    out->assign(data, data + size);
    return true;
  }
  if (compression == "zstd") return Zstd(data, size, uncompressed_size, out, error);
  if (compression == "lz4") return Lz4(data, size, uncompressed_size, out, error);
  *error = "chunk compression '" + compression + "' is not supported (only none, zstd, lz4)";
  return false;
}

}  // namespace cleggtune::bag
