#include "cleggtune/common/cancellation.h"

namespace cleggtune {

std::atomic<bool>& CancellationFlag() {
  static std::atomic<bool> flag{false};
  static_assert(std::atomic<bool>::is_always_lock_free, "the flag is set from a signal handler");
  return flag;
}

}  // namespace cleggtune
