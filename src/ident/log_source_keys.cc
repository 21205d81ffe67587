// The form of a bag's field paths, checked where the study file and line
// are known (ident/log_source_keys.h).
#include <cctype>
#include <cstddef>
#include <string>

#include "cleggtune/common/excerpt.h"
#include "ident/log_source_keys.h"

namespace cleggtune::internal {

// Why `path` is not a field path (name.name[3].name: names of letters,
// digits and '_', array indices of at most 9 digits), "" when it is. The
// bag reader looks the names up in the message type; this checks the form
// where the file and line are known (an index beyond 64 bits once ended in
// a bare "stoll" and exit 1).
std::string FieldPathProblem(const std::string& path) {
  if (path.empty()) return "a field path must not be empty";
  const std::string shown = QuoteExcerpt(path);
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = path.find('.', start);
    const std::string piece = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    const std::size_t bracket = piece.find('[');
    const std::string name = piece.substr(0, bracket);
    if (name.empty()) return "field path " + shown + " has an empty field name";
    for (char c : name)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_'))
        return "field path " + shown + ": a field name has letters, digits and '_' only";
    if (bracket != std::string::npos) {
      const std::string index = piece.substr(bracket + 1);
      if (index.size() < 2 || index.back() != ']' ||
          index.find_first_not_of("0123456789") != index.size() - 1)
        return "field path " + shown + ": bad array index (use name[3])";
      if (index.size() - 1 > 9) return "field path " + shown + ": the array index has more than 9 digits";
    }
    if (dot == std::string::npos) return "";
    start = dot + 1;
  }
}

}  // namespace cleggtune::internal
