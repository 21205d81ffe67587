#include "cleggtune/common/byte_codec.h"

#include <cstring>

namespace cleggtune {

void ByteCodec::Raw(void* data, std::size_t n) {
  if (!reading_) {
    out_->append(static_cast<const char*>(data), n);
    return;
  }
  if (n > in_.size() - pos_)
    throw ByteCodecError("truncated message: " + std::to_string(n) + " bytes wanted, " +
                         std::to_string(in_.size() - pos_) + " left");
  std::memcpy(data, in_.data() + pos_, n);
  pos_ += n;
}

void Code(ByteCodec& c, std::string& s) {
  const std::size_t n = CodeSize(c, s.size());
  if (c.reading()) s.resize(n);
  if (n > 0) c.Raw(s.data(), n);
}

}  // namespace cleggtune
