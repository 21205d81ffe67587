// MCAP chunk decompression: the one file that calls libzstd and liblz4.
// MCAP's "zstd" chunks are zstd frames and its "lz4" chunks LZ4 frames
// (lz4frame.h, not raw blocks); both declare or imply the uncompressed size,
// which the chunk record states too and is checked.
#include <lz4frame.h>
#include <unistd.h>
#include <zstd.h>

#include <cerrno>
#include <cstring>
#include <memory>
#include <string>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/printable.h"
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
  // A frame that declares its size must declare the chunk record's.
  const unsigned long long declared = ZSTD_getFrameContentSize(data, size);
  if (declared == ZSTD_CONTENTSIZE_ERROR) {
    *error = "not a zstd frame";
    return false;
  }
  if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != expected) {
    *error = "the zstd frame declares " + std::to_string(declared) + " bytes, the chunk record says " +
             std::to_string(expected);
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


// The declared size against the global cap and the codec's largest ratio.
bool Plausible(std::uint64_t ratio, std::size_t size, std::size_t uncompressed_size, const char* codec,
               std::string* error) {
  if (uncompressed_size > kMaxChunkBytes) {
    *error = "the chunk declares " + std::to_string(uncompressed_size) + " uncompressed bytes, more than the limit of " +
             std::to_string(kMaxChunkBytes) + " (corrupt, or a chunk too large to read)";
    return false;
  }
  const std::uint64_t most = static_cast<std::uint64_t>(size) * ratio + kCodecSlackBytes;
  if (uncompressed_size > most) {
    *error = "the chunk declares " + std::to_string(uncompressed_size) + " uncompressed bytes, more than " + codec +
             " can make of its " + std::to_string(size) + " compressed bytes (at most " + std::to_string(most) +
             "): corrupt";
    return false;
  }
  return true;
}

}  // namespace

bool DecompressChunk(const std::string& compression, const std::uint8_t* data, std::size_t size,
                     std::size_t uncompressed_size, std::vector<std::uint8_t>* out, std::string* error) {
  if (compression == "zstd" && !Plausible(kZstdMaxRatio, size, uncompressed_size, "zstd", error)) return false;
  if (compression == "lz4" && !Plausible(kLz4MaxRatio, size, uncompressed_size, "lz4", error)) return false;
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
  *error = "chunk compression '" + Printable(compression) + "' is not supported (only none, zstd, lz4)";
  return false;
}

bool DecompressFile(int fd, std::uint64_t size, std::uint64_t max_bytes, std::vector<std::uint8_t>* out,
                    std::string* error) {
  std::unique_ptr<ZSTD_DCtx, ZstdDCtxDeleter> ctx(ZSTD_createDCtx());
  if (!ctx) {
    *error = "ZSTD_createDCtx failed";
    return false;
  }
  out->clear();
  std::vector<std::uint8_t> in(ZSTD_DStreamInSize());
  std::vector<std::uint8_t> buffer(ZSTD_DStreamOutSize());
  std::uint64_t offset = 0;
  std::size_t last = 1;  // ZSTD_decompressStream's hint: 0 after a complete frame
  while (offset < size) {
    ThrowIfCancelled();
    const ssize_t got = ::pread(fd, in.data(), in.size(), static_cast<off_t>(offset));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) {
      *error = "byte " + std::to_string(offset) + " of the compressed file: read error: " +
               (got < 0 ? std::strerror(errno) : "end of file");
      return false;
    }
    ZSTD_inBuffer input{in.data(), static_cast<std::size_t>(got), 0};
    bool full = false;  // (a full output buffer: the decoder may hold more)
    while (input.pos < input.size || full) {
      ZSTD_outBuffer output{buffer.data(), buffer.size(), 0};
      last = ZSTD_decompressStream(ctx.get(), &output, &input);
      full = output.pos == output.size;
      if (ZSTD_isError(last)) {
        *error = "byte " + std::to_string(offset + input.pos) + " of the compressed file: " + ZSTD_getErrorName(last);
        return false;
      }
      if (output.pos > max_bytes - out->size()) {
        *error = "it decompresses to more than " + std::to_string(max_bytes) +
                 " bytes (the limit for a compressed bag file; decompress it with `zstd -d` first)";
        return false;
      }
      out->insert(out->end(), buffer.data(), buffer.data() + output.pos);
    }
    offset += static_cast<std::uint64_t>(got);
  }
  if (last != 0) {
    *error = "byte " + std::to_string(size) + " of the compressed file: the zstd frame ends early (truncated)";
    return false;
  }
  return true;
}

}  // namespace cleggtune::bag
