#include "sim/sundials_plumbing.h"

#include <sstream>

namespace cleggtune::sundials {

void Check(int flag, const char* call) {
  if (flag < 0) {
    std::ostringstream os;
    os << call << " failed with flag " << flag;
    throw std::runtime_error(os.str());
  }
}

#if SUNDIALS_VERSION_MAJOR < 7
void CaptureError(int /*code*/, const char* module, const char* function, char* msg,
                  void* user_data) {
  auto* error = static_cast<std::string*>(user_data);
  *error = std::string(module ? module : "") + "::" + (function ? function : "") + ": " +
           (msg ? msg : "");
}
#endif

}  // namespace cleggtune::sundials
