// CDR (XCDR1) decoding of chosen numeric fields (ros2_message.h).
#include <algorithm>
#include <charconv>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "cleggtune/common/printable.h"
#include "ident/bag/ros2_message.h"

namespace cleggtune::bag {
namespace {

constexpr std::size_t kHeaderBytes = 4;  // encapsulation kind (2) + options (2)
constexpr int kMaxDepth = kMaxNestingDepth;

struct PathPart {
  std::string name;
  std::int64_t element = -1;
};

std::vector<PathPart> SplitPath(const std::string& path) {
  std::vector<PathPart> parts;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t dot = path.find('.', start);
    std::string piece = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    PathPart part;
    const std::size_t bracket = piece.find('[');
    if (bracket != std::string::npos) {
      const std::size_t close = piece.find(']', bracket);
      const std::string index = piece.substr(bracket + 1, close == std::string::npos ? std::string::npos : close - bracket - 1);
      if (close != piece.size() - 1 || index.empty() || index.find_first_not_of("0123456789") != std::string::npos) {
        throw std::invalid_argument("'" + Printable(path) + "': bad array index in '" + piece + "' (use name[3])");
      }
      std::uint64_t element = 0;
      const auto r = std::from_chars(index.data(), index.data() + index.size(), element);
      if (r.ec != std::errc() || element >= kMaxArrayLength) {
        throw std::invalid_argument("'" + Printable(path) + "': array index " + index + " is beyond any array (at most " +
                                    std::to_string(kMaxArrayLength - 1) + ")");
      }
      part.element = static_cast<std::int64_t>(element);
      piece = piece.substr(0, bracket);
    }
    if (piece.empty()) throw std::invalid_argument("'" + Printable(path) + "' has an empty field name");
    part.name = piece;
    parts.push_back(part);
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

std::string Listing(const MsgSchema& schema) { return schema.NumericPathListing(); }

class Cursor {
 public:
  Cursor(const std::uint8_t* data, std::size_t size, bool little) : data_(data), size_(size), little_(little) {}

  bool Align(std::size_t n, std::string* error) {
    const std::size_t rel = pos_ - kHeaderBytes;
    const std::size_t aligned = kHeaderBytes + (rel + n - 1) / n * n;
    if (aligned > size_) return Fail(aligned - pos_, error);
    pos_ = aligned;
    return true;
  }
  bool Skip(std::size_t n, std::string* error) {
    if (n > size_ - pos_) return Fail(n, error);
    pos_ += n;
    return true;
  }
  // Reads a primitive of `bytes` (aligned) into an unsigned integer.
  bool Raw(int bytes, std::uint64_t* out, std::string* error) {
    if (!Align(bytes, error) || static_cast<std::size_t>(bytes) > size_ - pos_) return Fail(bytes, error);
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) {
      const std::uint64_t b = data_[pos_ + (little_ ? i : bytes - 1 - i)];
      v |= b << (8 * i);
    }
    pos_ += bytes;
    *out = v;
    return true;
  }
  bool Count(std::uint32_t* n, std::string* error) {
    std::uint64_t v = 0;
    if (!Raw(4, &v, error)) return false;
    *n = static_cast<std::uint32_t>(v);
    if (*n > size_ - pos_) {
      *error = "byte " + std::to_string(pos_ - 4) + ": length " + std::to_string(*n) + " exceeds the " +
               std::to_string(size_ - pos_) + " bytes left in the message";
      return false;
    }
    return true;
  }
  std::size_t pos() const { return pos_; }
  std::size_t left() const { return size_ - pos_; }
  const std::uint8_t* here() const { return data_ + pos_; }

 private:
  bool Fail(std::size_t need, std::string* error) {
    *error = "byte " + std::to_string(pos_) + ": the message ends (" + std::to_string(size_) +
             " bytes) where " + std::to_string(need) + " more are needed";
    return false;
  }
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = kHeaderBytes;
  bool little_;
};

double ToDouble(Primitive p, std::uint64_t raw) {
  switch (p) {
    case Primitive::kBool: return raw ? 1.0 : 0.0;
    case Primitive::kByte: case Primitive::kChar: case Primitive::kUint8: case Primitive::kUint16:
    case Primitive::kUint32: case Primitive::kUint64: return static_cast<double>(raw);
    case Primitive::kInt8: return static_cast<double>(static_cast<std::int8_t>(raw));
    case Primitive::kInt16: return static_cast<double>(static_cast<std::int16_t>(raw));
    case Primitive::kInt32: return static_cast<double>(static_cast<std::int32_t>(raw));
    case Primitive::kInt64: return static_cast<double>(static_cast<std::int64_t>(raw));
    case Primitive::kFloat32: {
      const std::uint32_t bits = static_cast<std::uint32_t>(raw);
      float f;
      std::memcpy(&f, &bits, sizeof f);
      return f;
    }
    case Primitive::kFloat64: {
      double d;
      std::memcpy(&d, &raw, sizeof d);
      return d;
    }
    default: return 0.0;
  }
}

struct Walker {
  const MsgSchema& schema;
  const std::vector<CdrFieldReader::Node>& nodes;
  Cursor cursor;
  double* values;
  std::string* error;
  int remaining;  // leaves still to read: 0 ends the walk early

  bool SkipOne(const MsgField& f, int depth) {
    if (f.primitive == Primitive::kNone) return SkipType(f.type, depth + 1);
    if (f.primitive == Primitive::kString) {
      std::uint32_t n = 0;
      return cursor.Count(&n, error) && cursor.Skip(n, error);
    }
    if (f.primitive == Primitive::kWString) {
      *error = "field '" + Printable(f.name) + "' is a wstring, which this reader does not decode";
      return false;
    }
    std::uint64_t ignored;
    return cursor.Raw(PrimitiveSize(f.primitive), &ignored, error);
  }

  bool ElementCount(const MsgField& f, std::uint32_t* n) {
    if (f.array == ArrayKind::kScalar) {
      *n = 1;
      return true;
    }
    if (f.array == ArrayKind::kFixed) {
      *n = f.length;
      return true;
    }
    return cursor.Count(n, error);
  }

  // The fewest bytes one element of `f` takes (0: a type without data).
  std::uint64_t ElementMinBytes(const MsgField& f) const {
    if (f.primitive == Primitive::kNone) return schema.types[f.type].min_bytes;
    if (f.primitive == Primitive::kString || f.primitive == Primitive::kWString) return 4;
    return static_cast<std::uint64_t>(PrimitiveSize(f.primitive));
  }

  // n elements of `f` must fit in what is left of the message: this bounds
  // every loop over elements by the message's size (a fixed array of
  // 4294967295 nested types cannot make a 100-byte message take minutes).
  bool ElementsFit(const MsgField& f, std::uint32_t n) {
    const std::uint64_t one = ElementMinBytes(f);
    if (one == 0 || n == 0 || one <= cursor.left() / n) return true;
    *error = "byte " + std::to_string(cursor.pos()) + ": field '" + Printable(f.name) + "' has " + std::to_string(n) +
             " elements of at least " + std::to_string(one) + " bytes each, more than the " +
             std::to_string(cursor.left()) + " bytes left in the message";
    return false;
  }

  bool SkipField(const MsgField& f, int depth) {
    std::uint32_t n = 0;
    if (!ElementCount(f, &n)) return false;
    const int size = PrimitiveSize(f.primitive);
    if (size > 0) {  // fixed-size primitives: one alignment, then n * size bytes
      if (n == 0) return true;
      return cursor.Align(size, error) && cursor.Skip(static_cast<std::size_t>(n) * size, error);
    }
    if (ElementMinBytes(f) == 0 && f.primitive == Primitive::kNone) return true;  // no data in any element
    if (!ElementsFit(f, n)) return false;
    for (std::uint32_t e = 0; e < n; ++e) {
      if (!SkipOne(f, depth)) return false;
    }
    return true;
  }

  bool SkipType(int type, int depth) {
    if (depth > kMaxDepth) {
      *error = "messages nested deeper than " + std::to_string(kMaxDepth) + " levels";
      return false;
    }
    for (const MsgField& f : schema.types[type].fields) {
      if (!SkipField(f, depth)) return false;
    }
    return true;
  }

  bool ReadWant(const MsgField& f, const CdrFieldReader::Node::Want& w, int depth) {
    if (w.child >= 0) return WalkNode(w.child, depth + 1);
    std::uint64_t raw = 0;
    if (!cursor.Raw(PrimitiveSize(f.primitive), &raw, error)) return false;
    values[w.slot] = ToDouble(f.primitive, raw);
    --remaining;
    return true;
  }

  // Walks the type of node `index`, reading its wants; true also when it
  // stopped early because every leaf was read (remaining == 0).
  bool WalkNode(int index, int depth) {
    const CdrFieldReader::Node& node = nodes[index];
    const std::vector<MsgField>& fields = schema.types[node.type].fields;
    std::size_t w = 0;
    for (std::size_t i = 0; i < fields.size() && remaining > 0; ++i) {
      const MsgField& f = fields[i];
      if (w >= node.wants.size() || node.wants[w].field != static_cast<int>(i)) {
        if (!SkipField(f, depth)) return false;
        continue;
      }
      std::uint32_t n = 0;
      if (!ElementCount(f, &n)) return false;
      if (f.array == ArrayKind::kScalar) {
        if (!ReadWant(f, node.wants[w++], depth)) return false;
        continue;
      }
      if (!ElementsFit(f, n)) return false;
      for (std::uint32_t e = 0; e < n && remaining > 0; ++e) {
        if (w < node.wants.size() && node.wants[w].field == static_cast<int>(i) &&
            node.wants[w].element == static_cast<std::int64_t>(e)) {
          if (!ReadWant(f, node.wants[w++], depth)) return false;
        } else if (!SkipOne(f, depth)) {
          return false;
        }
      }
      if (remaining > 0 && w < node.wants.size() && node.wants[w].field == static_cast<int>(i)) {
        *error = "field '" + Printable(f.name) + "' has " + std::to_string(n) + " elements; element " +
                 std::to_string(node.wants[w].element) + " was asked for";
        return false;
      }
    }
    return true;
  }
};

}  // namespace

CdrFieldReader::CdrFieldReader(const MsgSchema& schema, const std::vector<std::string>& paths)
    : schema_(&schema) {
  nodes_.push_back(Node{0, {}});
  for (std::size_t slot = 0; slot < paths.size(); ++slot) {
    const std::string& path = paths[slot];
    const std::vector<PathPart> parts = SplitPath(path);
    int node = 0;
    for (std::size_t p = 0; p < parts.size(); ++p) {
      const MsgType& type = schema.types[nodes_[node].type];
      int field = -1;
      for (std::size_t i = 0; i < type.fields.size(); ++i) {
        if (type.fields[i].name == parts[p].name) field = static_cast<int>(i);
      }
      if (field < 0) {
        throw std::invalid_argument(schema.types[0].name + " has no field '" + Printable(path) + "' ('" + parts[p].name +
                                    "' is not a field of " + type.name + "); its numeric fields: " + Listing(schema));
      }
      const MsgField& f = type.fields[field];
      if ((f.array == ArrayKind::kScalar) != (parts[p].element < 0)) {
        throw std::invalid_argument("'" + Printable(path) + "': " + parts[p].name +
                                    (f.array == ArrayKind::kScalar ? " is not an array" : " is an array: name an element, e.g. " +
                                                                                              parts[p].name + "[0]"));
      }
      if (f.array == ArrayKind::kFixed && parts[p].element >= static_cast<std::int64_t>(f.length)) {
        throw std::invalid_argument("'" + Printable(path) + "': " + parts[p].name + " has " + std::to_string(f.length) + " elements");
      }
      const bool last = p + 1 == parts.size();
      if (f.primitive == Primitive::kNone && last) {
        throw std::invalid_argument("'" + Printable(path) + "' is a " + f.type_name +
                                    ", not a number; its numeric fields: " + Listing(schema));
      }
      if (f.primitive != Primitive::kNone && !last) {
        throw std::invalid_argument("'" + Printable(path) + "': " + parts[p].name + " is a " + PrimitiveName(f.primitive) +
                                    " and has no fields");
      }
      if (f.primitive == Primitive::kString || f.primitive == Primitive::kWString) {
        throw std::invalid_argument("'" + Printable(path) + "' is a string, not a number; numeric fields: " + Listing(schema));
      }
      std::vector<Node::Want>& wants = nodes_[node].wants;
      auto it = std::find_if(wants.begin(), wants.end(), [&](const Node::Want& w) {
        return w.field == field && w.element == parts[p].element;
      });
      if (last) {
        if (it != wants.end()) {
          throw std::invalid_argument("'" + Printable(path) + "' is asked for twice");
        }
        wants.push_back(Node::Want{field, parts[p].element, -1, static_cast<int>(slot)});
      } else {
        if (it == wants.end()) {
          nodes_.push_back(Node{f.type, {}});
          // (re-take the reference: push_back may have moved the vector)
          nodes_[node].wants.push_back(Node::Want{field, parts[p].element, static_cast<int>(nodes_.size()) - 1, -1});
          node = static_cast<int>(nodes_.size()) - 1;
        } else {
          node = it->child;
        }
      }
    }
  }
  for (Node& n : nodes_) {
    std::sort(n.wants.begin(), n.wants.end(), [](const Node::Want& a, const Node::Want& b) {
      return a.field != b.field ? a.field < b.field : a.element < b.element;
    });
  }
  slots_ = paths.size();
}

bool CdrFieldReader::Extract(const std::uint8_t* data, std::size_t size, double* values, std::string* error) const {
  if (size < kHeaderBytes) {
    *error = "the message has " + std::to_string(size) + " bytes, fewer than the 4-byte CDR header";
    return false;
  }
  if (data[0] != 0 || data[1] > 1) {
    std::ostringstream why;
    why << "encapsulation " << std::hex << static_cast<int>(data[0]) << " " << static_cast<int>(data[1])
        << " is not plain CDR (00 00 big endian or 00 01 little endian); XCDR2 and parameter lists are not read";
    *error = why.str();
    return false;
  }
  Walker walker{*schema_, nodes_, Cursor(data, size, data[1] == 1), values, error, static_cast<int>(slots_)};
  if (slots_ == 0) return true;
  return walker.WalkNode(0, 0);
}

bool ExtractStrings(const MsgSchema& schema, const std::string& field, const std::uint8_t* data, std::size_t size,
                    std::vector<std::string>* out, std::string* error) {
  out->clear();
  if (size < kHeaderBytes || data[0] != 0 || data[1] > 1) {
    *error = "not a plain CDR message";
    return false;
  }
  const std::vector<CdrFieldReader::Node> none;
  Walker walker{schema, none, Cursor(data, size, data[1] == 1), nullptr, error, 0};
  for (const MsgField& f : schema.types[0].fields) {
    if (f.name != field) {
      if (!walker.SkipField(f, 0)) return false;
      continue;
    }
    if (f.primitive != Primitive::kString || f.array == ArrayKind::kScalar) {
      *error = "field '" + Printable(field) + "' is not an array of strings";
      return false;
    }
    std::uint32_t n = 0;
    if (!walker.ElementCount(f, &n) || !walker.ElementsFit(f, n)) return false;
    for (std::uint32_t e = 0; e < n; ++e) {
      std::uint32_t length = 0;
      if (!walker.cursor.Count(&length, error)) return false;
      const char* text = reinterpret_cast<const char*>(walker.cursor.here());
      // (the length counts the terminating NUL)
      out->emplace_back(text, length > 0 ? length - 1 : 0);
      if (!walker.cursor.Skip(length, error)) return false;
    }
    return true;
  }
  *error = schema.types[0].name + " has no field '" + Printable(field) + "'";
  return false;
}

}  // namespace cleggtune::bag
