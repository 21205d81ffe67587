// ros2msg definitions: parsing, type resolution, the built-in standard
// types (ros2_message.h).
#include <algorithm>
#include <cctype>
#include <charconv>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>

#include "cleggtune/common/cancellation.h"
#include "cleggtune/common/printable.h"
#include "ident/bag/ros2_message.h"

namespace cleggtune::bag {
namespace {

const std::map<std::string, Primitive>& Primitives() {
  static const std::map<std::string, Primitive> m = {
      {"bool", Primitive::kBool},       {"byte", Primitive::kByte},       {"char", Primitive::kChar},
      {"int8", Primitive::kInt8},       {"uint8", Primitive::kUint8},     {"int16", Primitive::kInt16},
      {"uint16", Primitive::kUint16},   {"int32", Primitive::kInt32},     {"uint32", Primitive::kUint32},
      {"int64", Primitive::kInt64},     {"uint64", Primitive::kUint64},   {"float32", Primitive::kFloat32},
      {"float64", Primitive::kFloat64}, {"string", Primitive::kString},   {"wstring", Primitive::kWString},
  };
  return m;
}

std::string Trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::string PackageOf(const std::string& normalised) {
  const std::size_t slash = normalised.find('/');
  return slash == std::string::npos ? "" : normalised.substr(0, slash);
}

bool IsIdentifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

// A message type as written: Name, pkg/Name or pkg/msg/Name, each part an
// identifier (anything else, e.g. a/b/msg/C, would not normalise to one name).
bool IsTypeName(const std::string& s) {
  std::size_t parts = 0, start = 0;
  while (true) {
    const std::size_t slash = s.find('/', start);
    if (!IsIdentifier(s.substr(start, slash == std::string::npos ? std::string::npos : slash - start))) return false;
    ++parts;
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  return parts <= 3;
}

std::string Line(int number) { return "line " + std::to_string(number) + ": "; }

struct RawType {
  std::string name;
  std::vector<std::pair<MsgField, int>> fields;  // field, line
};

// Splits the text into the root and its "MSG:" sections.
std::vector<RawType> Sections(const std::string& root_type, const std::string& text) {
  std::vector<RawType> out(1);
  out[0].name = NormaliseTypeName(root_type);
  std::istringstream in(text);
  std::string line;
  int number = 0;
  bool expect_msg = false;
  while (std::getline(in, line)) {
    ++number;
    if (number % 4096 == 0) ThrowIfCancelled();
    std::string s = line;
    const std::size_t hash = s.find('#');
    const std::string trimmed_full = Trim(s);
    if (!trimmed_full.empty() && trimmed_full.find_first_not_of('=') == std::string::npos &&
        trimmed_full.size() >= 3) {
      expect_msg = true;
      continue;
    }
    if (hash != std::string::npos) s = s.substr(0, hash);
    s = Trim(s);
    if (s.empty()) continue;
    if (s.rfind("MSG:", 0) == 0) {
      RawType t;
      const std::string written = Trim(s.substr(4));
      if (!IsTypeName(written) || written.find('/') == std::string::npos) {
        throw std::invalid_argument(Line(number) + "'MSG: " + Printable(written) +
                                    "' does not name a type as pkg/Type or pkg/msg/Type");
      }
      t.name = NormaliseTypeName(written);
      out.push_back(std::move(t));
      expect_msg = false;
      continue;
    }
    if (expect_msg) {
      throw std::invalid_argument("line " + std::to_string(number) +
                                  ": expected 'MSG: pkg/Type' after the '====' separator, got '" + Printable(s) + "'");
    }
    // TYPE NAME [DEFAULT] or TYPE NAME=VALUE
    std::istringstream words(s);
    std::string type, name;
    words >> type >> name;
    if (type.empty() || name.empty()) {
      throw std::invalid_argument("line " + std::to_string(number) + ": expected 'TYPE NAME', got '" + Printable(s) + "'");
    }
    // TYPE NAME=VALUE is a constant (not serialised); "<=" is a bound.
    bool constant = false;
    for (std::size_t p = s.find('='); p != std::string::npos; p = s.find('=', p + 1)) {
      if (p == 0 || s[p - 1] != '<') {
        constant = true;
        break;
      }
    }
    if (constant) continue;
    if (name.find('=') != std::string::npos) continue;
    if (!IsIdentifier(name)) {
      throw std::invalid_argument(Line(number) + "field name '" + Printable(name) + "' is not an identifier");
    }
    MsgField f;
    f.name = name;
    std::string base = type;
    const std::size_t bracket = base.find('[');
    if (bracket != std::string::npos) {
      const std::size_t close = base.find(']', bracket);
      if (close == std::string::npos) {
        throw std::invalid_argument("line " + std::to_string(number) + ": unclosed '[' in '" + Printable(type) + "'");
      }
      if (close + 1 != base.size()) {
        throw std::invalid_argument(Line(number) + "text after ']' in '" + Printable(type) + "'");
      }
      std::string inside = base.substr(bracket + 1, close - bracket - 1);
      base = base.substr(0, bracket);
      if (inside.empty()) {
        f.array = ArrayKind::kSequence;
      } else {
        f.array = ArrayKind::kFixed;
        if (inside.rfind("<=", 0) == 0) {
          f.array = ArrayKind::kBounded;
          inside = inside.substr(2);
        }
        std::uint64_t n = 0;
        const auto r = std::from_chars(inside.data(), inside.data() + inside.size(), n);
        if (r.ec == std::errc::result_out_of_range || (r.ec == std::errc() && n > kMaxArrayLength)) {
          throw std::invalid_argument(Line(number) + "array size '" + Printable(inside) + "' exceeds " +
                                      std::to_string(kMaxArrayLength) + " (CDR counts are 32-bit)");
        }
        if (r.ec != std::errc() || r.ptr != inside.data() + inside.size()) {
          throw std::invalid_argument(Line(number) + "bad array size '" + Printable(inside) + "'");
        }
        f.length = static_cast<std::uint32_t>(n);
      }
    }
    // Bounded strings: string<=N / wstring<=N.
    const std::size_t le = base.find("<=");
    if (le != std::string::npos) base = base.substr(0, le);
    const auto prim = Primitives().find(base);
    if (prim != Primitives().end()) {
      f.primitive = prim->second;
    } else if (base == "time" || base == "duration") {
      f.type_name = base == "time" ? "builtin_interfaces/Time" : "builtin_interfaces/Duration";
    } else {
      if (!IsTypeName(base)) {
        throw std::invalid_argument(Line(number) + "type '" + Printable(base) +
                                    "' is not a primitive, Name, pkg/Name or pkg/msg/Name");
      }
      f.type_name = base;
    }
    out.back().fields.emplace_back(std::move(f), number);
  }
  return out;
}

std::string Resolve(const std::string& written, const std::string& package) {
  if (written == "Header") return "std_msgs/Header";
  if (written.find('/') != std::string::npos) return NormaliseTypeName(written);
  return package + "/" + written;
}

}  // namespace

const char* PrimitiveName(Primitive p) {
  for (const auto& [name, value] : Primitives()) {
    if (value == p) return name.c_str();
  }
  return "message";
}

int PrimitiveSize(Primitive p) {
  switch (p) {
    case Primitive::kBool: case Primitive::kByte: case Primitive::kChar: case Primitive::kInt8:
    case Primitive::kUint8: return 1;
    case Primitive::kInt16: case Primitive::kUint16: return 2;
    case Primitive::kInt32: case Primitive::kUint32: case Primitive::kFloat32: return 4;
    case Primitive::kInt64: case Primitive::kUint64: case Primitive::kFloat64: return 8;
    default: return 0;
  }
}

std::string NormaliseTypeName(const std::string& name) {
  const std::string s = Trim(name);
  const std::size_t a = s.find('/');
  if (a == std::string::npos) return s;
  const std::size_t b = s.find('/', a + 1);
  if (b == std::string::npos) return s;
  return s.substr(0, a) + s.substr(b);  // pkg/msg/Type -> pkg/Type
}

int MsgSchema::Find(const std::string& name) const {
  const auto it = by_name.find(name);
  return it == by_name.end() ? -1 : it->second;
}

bool MsgSchema::HasHeader() const {
  auto field = [&](int type, const char* name) -> const MsgField* {
    for (const MsgField& f : types[type].fields) {
      if (f.name == name && f.array == ArrayKind::kScalar) return &f;
    }
    return nullptr;
  };
  const MsgField* header = field(0, "header");
  if (!header || header->type < 0 || types[header->type].name != "std_msgs/Header") return false;
  const MsgField* stamp = field(header->type, "stamp");
  if (!stamp || stamp->type < 0) return false;
  const MsgField* sec = field(stamp->type, "sec");
  const MsgField* nanosec = field(stamp->type, "nanosec");
  return sec && nanosec && sec->primitive == Primitive::kInt32 && nanosec->primitive == Primitive::kUint32;
}

std::vector<std::string> MsgSchema::NumericPaths(std::size_t max) const {
  std::vector<std::string> out;
  if (types.empty()) return out;
  // Depth-first with an explicit stack; sequences are shown as name[i], fixed
  // arrays as name[0..N-1]. Subtrees without numeric leaves are not entered,
  // so the walk ends after `max` leaves.
  struct Frame {
    int type;
    std::size_t field;
    std::string prefix;
  };
  std::vector<Frame> stack{{0, 0, ""}};
  while (!stack.empty() && out.size() < max) {
    Frame& top = stack.back();
    if (top.field >= types[top.type].fields.size()) {
      stack.pop_back();
      continue;
    }
    const MsgField& f = types[top.type].fields[top.field++];
    std::string p = top.prefix + f.name;
    if (f.array == ArrayKind::kFixed) p += "[0.." + std::to_string(f.length ? f.length - 1 : 0) + "]";
    else if (f.array != ArrayKind::kScalar) p += "[i]";
    if (f.primitive == Primitive::kNone) {
      if (f.type >= 0 && types[f.type].numeric_leaves > 0) stack.push_back({f.type, 0, p + "."});
    } else if (f.primitive != Primitive::kString && f.primitive != Primitive::kWString) {
      out.push_back(std::move(p));
    }
  }
  return out;
}

std::string MsgSchema::NumericPathListing() const {
  std::string s;
  for (const std::string& p : NumericPaths(kMaxListedPaths)) s += (s.empty() ? "" : ", ") + Printable(p);
  const std::uint64_t total = types.empty() ? 0 : types[0].numeric_leaves;
  if (total > kMaxListedPaths) s += " and " + std::to_string(total - kMaxListedPaths) + " more";
  if (s.empty()) s = "none";
  return s;
}

namespace {

std::uint64_t SaturatingAdd(std::uint64_t a, std::uint64_t b) { return a > UINT64_MAX - b ? UINT64_MAX : a + b; }
std::uint64_t SaturatingMul(std::uint64_t a, std::uint64_t b) {
  return b != 0 && a > UINT64_MAX / b ? UINT64_MAX : a * b;
}

// One pass over the types in dependency order (an explicit stack, not
// recursion: a definition may nest 100 000 types): refuses a type that
// contains itself (CDR has no recursive types) and nesting deeper than
// kMaxNestingDepth, and fills min_bytes and numeric_leaves.
void CheckAndMeasure(MsgSchema* schema) {
  std::vector<MsgType>& types = schema->types;
  std::vector<int> state(types.size(), 0);  // 0 new, 1 on the stack, 2 done
  std::vector<int> depth(types.size(), 1);
  struct Frame {
    int type;
    std::size_t field;
  };
  std::vector<Frame> stack{{0, 0}};
  state[0] = 1;
  std::size_t steps = 0;
  while (!stack.empty()) {
    if (++steps % 65536 == 0) ThrowIfCancelled();
    Frame& top = stack.back();
    MsgType& t = types[top.type];
    if (top.field < t.fields.size()) {
      const MsgField& f = t.fields[top.field++];
      if (f.type < 0) continue;
      if (state[f.type] == 1) throw std::invalid_argument("type " + Printable(types[f.type].name) + " contains itself");
      if (state[f.type] == 0) {
        if (stack.size() >= static_cast<std::size_t>(kMaxNestingDepth)) {
          throw std::invalid_argument("type " + Printable(types[0].name) + " nests message types deeper than " +
                                      std::to_string(kMaxNestingDepth) + " levels (at " + Printable(types[f.type].name) +
                                      ")");
        }
        state[f.type] = 1;
        stack.push_back({f.type, 0});
      }
      continue;
    }
    // All fields' types are done: measure this one.
    std::uint64_t bytes = 0, leaves = 0;
    int d = 1;
    for (const MsgField& f : t.fields) {
      std::uint64_t one_bytes = 0, one_leaves = 0;
      if (f.type >= 0) {
        one_bytes = types[f.type].min_bytes;
        one_leaves = types[f.type].numeric_leaves;
        d = std::max(d, depth[f.type] + 1);
      } else {
        one_bytes = f.primitive == Primitive::kString || f.primitive == Primitive::kWString
                        ? 4
                        : static_cast<std::uint64_t>(PrimitiveSize(f.primitive));
        one_leaves = f.primitive == Primitive::kString || f.primitive == Primitive::kWString ? 0 : 1;
      }
      if (f.array == ArrayKind::kFixed) bytes = SaturatingAdd(bytes, SaturatingMul(one_bytes, f.length));
      else if (f.array == ArrayKind::kScalar) bytes = SaturatingAdd(bytes, one_bytes);
      else bytes = SaturatingAdd(bytes, 4);  // the count
      leaves = SaturatingAdd(leaves, one_leaves);
    }
    if (d > kMaxNestingDepth) {
      throw std::invalid_argument("type " + Printable(types[0].name) + " nests message types deeper than " +
                                  std::to_string(kMaxNestingDepth) + " levels");
    }
    depth[top.type] = d;
    t.min_bytes = bytes;
    t.numeric_leaves = leaves;
    state[top.type] = 2;
    stack.pop_back();
  }
}

int AddType(MsgSchema* schema, const std::string& name) {
  const int index = static_cast<int>(schema->types.size());
  schema->types.push_back(MsgType{name, {}});
  schema->by_name.emplace(name, index);
  return index;
}

}  // namespace

MsgSchema ParseRos2Msg(const std::string& root_type, const std::string& text) {
  if (!IsTypeName(Trim(root_type)) || Trim(root_type).find('/') == std::string::npos) {
    throw std::invalid_argument("the type name '" + Printable(root_type) + "' is not pkg/Type or pkg/msg/Type");
  }
  std::vector<RawType> raw = Sections(root_type, text);
  MsgSchema schema;
  // Fields of each type by index (a repeated definition: the first wins).
  std::vector<const RawType*> source;
  for (const RawType& r : raw) {
    if (schema.Find(r.name) >= 0) continue;
    AddType(&schema, r.name);
    source.push_back(&r);
  }
  // Resolve message types; missing ones from the built-ins (a bounded set:
  // each is parsed once per definition).
  for (std::size_t i = 0; i < schema.types.size(); ++i) {
    if (i % 4096 == 0) ThrowIfCancelled();
    if (i >= source.size() || source[i] == nullptr) continue;  // a built-in, resolved already
    const std::string package = PackageOf(schema.types[i].name);
    for (const auto& [written, line] : source[i]->fields) {
      MsgField f = written;
      if (f.primitive == Primitive::kNone) {
        const std::string name = Resolve(f.type_name, package);
        int index = schema.Find(name);
        if (index < 0) {
          const std::string builtin = BuiltinDefinition(name);
          if (builtin.empty()) {
            throw std::invalid_argument("line " + std::to_string(line) + ": field '" + Printable(f.name) + "' of " +
                                        Printable(schema.types[i].name) + " has type " + Printable(name) +
                                        ", which the definition does not contain");
          }
          const MsgSchema dep = ParseRos2Msg(name, builtin);
          // Append dep's types (those not present yet) with remapped indices.
          std::vector<int> remap(dep.types.size());
          std::vector<bool> added(dep.types.size(), false);
          for (std::size_t d = 0; d < dep.types.size(); ++d) {
            const int have = schema.Find(dep.types[d].name);
            added[d] = have < 0;
            remap[d] = have >= 0 ? have : AddType(&schema, dep.types[d].name);
          }
          for (std::size_t d = 0; d < dep.types.size(); ++d) {
            if (!added[d]) continue;
            for (MsgField g : dep.types[d].fields) {
              if (g.type >= 0) g.type = remap[g.type];
              schema.types[remap[d]].fields.push_back(g);
            }
          }
          index = remap[0];
        }
        f.type = index;
        f.type_name = name;
      }
      schema.types[i].fields.push_back(f);
    }
  }
  CheckAndMeasure(&schema);
  return schema;
}

std::string BuiltinDefinition(const std::string& type) {
  static const std::map<std::string, std::string> defs = {
      {"builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n"},
      {"builtin_interfaces/Duration", "int32 sec\nuint32 nanosec\n"},
      {"std_msgs/Header", "builtin_interfaces/Time stamp\nstring frame_id\n"},
      {"geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n"},
      {"geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n"},
      {"geometry_msgs/Quaternion", "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"},
      {"geometry_msgs/Pose", "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n"},
      {"geometry_msgs/PoseWithCovariance", "geometry_msgs/Pose pose\nfloat64[36] covariance\n"},
      {"geometry_msgs/Twist", "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n"},
      {"geometry_msgs/TwistStamped", "std_msgs/Header header\ngeometry_msgs/Twist twist\n"},
      {"geometry_msgs/TwistWithCovariance", "geometry_msgs/Twist twist\nfloat64[36] covariance\n"},
      {"geometry_msgs/TwistWithCovarianceStamped",
       "std_msgs/Header header\ngeometry_msgs/TwistWithCovariance twist\n"},
      {"nav_msgs/Odometry",
       "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
       "geometry_msgs/TwistWithCovariance twist\n"},
  };
  const auto it = defs.find(NormaliseTypeName(type));
  return it == defs.end() ? "" : it->second;
}

}  // namespace cleggtune::bag
