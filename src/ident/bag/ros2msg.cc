// ros2msg definitions: parsing, type resolution, the built-in standard
// types (ros2_message.h).
#include <algorithm>
#include <cctype>
#include <charconv>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>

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
      t.name = NormaliseTypeName(Trim(s.substr(4)));
      out.push_back(std::move(t));
      expect_msg = false;
      continue;
    }
    if (expect_msg) {
      throw std::invalid_argument("line " + std::to_string(number) +
                                  ": expected 'MSG: pkg/Type' after the '====' separator, got '" + s + "'");
    }
    // TYPE NAME [DEFAULT] or TYPE NAME=VALUE
    std::istringstream words(s);
    std::string type, name;
    words >> type >> name;
    if (type.empty() || name.empty()) {
      throw std::invalid_argument("line " + std::to_string(number) + ": expected 'TYPE NAME', got '" + s + "'");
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
    MsgField f;
    f.name = name;
    std::string base = type;
    const std::size_t bracket = base.find('[');
    if (bracket != std::string::npos) {
      const std::size_t close = base.find(']', bracket);
      if (close == std::string::npos) {
        throw std::invalid_argument("line " + std::to_string(number) + ": unclosed '[' in '" + type + "'");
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
        unsigned long n = 0;
        const auto r = std::from_chars(inside.data(), inside.data() + inside.size(), n);
        if (r.ec != std::errc() || r.ptr != inside.data() + inside.size()) {
          throw std::invalid_argument("line " + std::to_string(number) + ": bad array size '" + inside + "'");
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
  for (std::size_t i = 0; i < types.size(); ++i) {
    if (types[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

bool MsgSchema::HasHeader() const {
  for (const MsgField& f : types[0].fields) {
    if (f.name == "header" && f.array == ArrayKind::kScalar && f.type >= 0 &&
        types[f.type].name == "std_msgs/Header") {
      return true;
    }
  }
  return false;
}

std::vector<std::string> MsgSchema::NumericPaths() const {
  std::vector<std::string> out;
  // Depth-first; sequences are shown as name[i], fixed arrays as name[0..N-1].
  struct Walker {
    const MsgSchema& s;
    std::vector<std::string>& out;
    int depth = 0;
    void Walk(int type, const std::string& prefix) {
      if (++depth > 16) return;
      for (const MsgField& f : s.types[type].fields) {
        std::string p = prefix + f.name;
        if (f.array == ArrayKind::kFixed) p += "[0.." + std::to_string(f.length ? f.length - 1 : 0) + "]";
        else if (f.array != ArrayKind::kScalar) p += "[i]";
        if (f.primitive == Primitive::kNone) Walk(f.type, p + ".");
        else if (f.primitive != Primitive::kString && f.primitive != Primitive::kWString) out.push_back(p);
      }
      --depth;
    }
  };
  Walker{*this, out}.Walk(0, "");
  return out;
}

MsgSchema ParseRos2Msg(const std::string& root_type, const std::string& text) {
  std::vector<RawType> raw = Sections(root_type, text);
  MsgSchema schema;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (schema.Find(raw[i].name) >= 0) continue;  // a repeated definition: the first wins
    MsgType t;
    t.name = raw[i].name;
    schema.types.push_back(std::move(t));
  }
  // Fields, resolving message types; missing ones from the built-ins.
  std::vector<std::vector<std::pair<MsgField, int>>> fields;
  for (const MsgType& t : schema.types) {
    for (const RawType& r : raw) {
      if (r.name == t.name) {
        fields.push_back(r.fields);
        break;
      }
    }
  }
  for (std::size_t i = 0; i < schema.types.size(); ++i) {
    const std::string package = PackageOf(schema.types[i].name);
    for (auto& [f, line] : fields[i]) {
      if (f.primitive == Primitive::kNone) {
        const std::string name = Resolve(f.type_name, package);
        int index = schema.Find(name);
        if (index < 0) {
          const std::string builtin = BuiltinDefinition(name);
          if (builtin.empty()) {
            throw std::invalid_argument("line " + std::to_string(line) + ": field '" + f.name + "' of " +
                                        schema.types[i].name + " has type " + name +
                                        ", which the definition does not contain");
          }
          const MsgSchema dep = ParseRos2Msg(name, builtin);
          // Append dep's types (those not present yet) with remapped indices.
          std::vector<int> remap(dep.types.size());
          for (std::size_t d = 0; d < dep.types.size(); ++d) {
            const int have = schema.Find(dep.types[d].name);
            if (have >= 0) {
              remap[d] = have;
            } else {
              remap[d] = static_cast<int>(schema.types.size());
              schema.types.push_back(MsgType{dep.types[d].name, {}});
              fields.emplace_back();  // resolved already below
            }
          }
          for (std::size_t d = 0; d < dep.types.size(); ++d) {
            MsgType& target = schema.types[remap[d]];
            if (!target.fields.empty() || dep.types[d].fields.empty()) continue;
            for (MsgField g : dep.types[d].fields) {
              if (g.type >= 0) g.type = remap[g.type];
              target.fields.push_back(g);
            }
          }
          index = schema.Find(name);
        }
        f.type = index;
        f.type_name = name;
      }
      schema.types[i].fields.push_back(f);
    }
  }
  // Recursion would never end in CDR: refuse a type that contains itself.
  std::vector<int> state(schema.types.size(), 0);
  std::function<void(int)> visit = [&](int t) {
    if (state[t] == 2) return;
    if (state[t] == 1) throw std::invalid_argument("type " + schema.types[t].name + " contains itself");
    state[t] = 1;
    for (const MsgField& f : schema.types[t].fields) {
      if (f.type >= 0 && f.array == ArrayKind::kScalar) visit(f.type);
      else if (f.type >= 0 && f.array == ArrayKind::kFixed) visit(f.type);
    }
    state[t] = 2;
  };
  visit(0);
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
