// Private to the bag reader (and its tests): ROS 2 message definitions
// (ros2msg text, as rosbag2 stores them with the schema of every topic) and
// the CDR decoder driven by them.
//
// ros2msg: the root type's fields, then each dependency after a line of '='
// and a line "MSG: pkg/Type". A field is `TYPE NAME [DEFAULT]`, TYPE a
// primitive (bool byte char int8..uint64 float32 float64 string wstring,
// string<=N) or a message type (Name = same package, pkg/Name, pkg/msg/Name;
// Header = std_msgs/Header), optionally followed by [] (sequence), [<=N]
// (bounded sequence) or [N] (fixed array). `TYPE NAME=VALUE` is a constant
// (not serialised); '#' starts a comment.
//
// CDR (XCDR1, the encoding of ROS 2 over DDS): a 4-byte encapsulation header
// (00 00 big endian, 00 01 little endian; then 2 option bytes), then the
// fields in order, each primitive aligned to its size (1, 2, 4, 8) relative
// to the byte after the header; strings are a uint32 length (including the
// terminating NUL) and the bytes; sequences a uint32 count and the elements;
// fixed arrays just the elements; nested types inline.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace cleggtune::bag {

// Limits of a definition (checked by ParseRos2Msg, so that every walk over a
// type is bounded): nesting depth (the CDR walkers recurse once per level),
// array sizes (CDR counts are 32-bit), and how many numeric paths an error
// message lists.
inline constexpr int kMaxNestingDepth = 64;
inline constexpr std::uint64_t kMaxArrayLength = 0xFFFFFFFFull;
inline constexpr std::size_t kMaxListedPaths = 20;

enum class Primitive {
  kNone,  // a message type
  kBool, kByte, kChar, kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kInt64, kUint64,
  kFloat32, kFloat64, kString, kWString,
};
const char* PrimitiveName(Primitive p);
// Serialised size of a fixed-size primitive (0 for strings).
int PrimitiveSize(Primitive p);

enum class ArrayKind { kScalar, kFixed, kBounded, kSequence };

struct MsgField {
  std::string name;
  std::string type_name;               // as written, for messages
  Primitive primitive = Primitive::kNone;
  int type = -1;                       // index into MsgSchema::types when not a primitive
  ArrayKind array = ArrayKind::kScalar;
  std::uint32_t length = 0;            // fixed length or bound
};

struct MsgType {
  std::string name;  // normalised "pkg/Type"
  std::vector<MsgField> fields;
  // Filled by ParseRos2Msg: the fewest bytes one value of the type takes in
  // CDR (padding aside; saturated), 0 for a type with no data at all, and
  // the number of numeric leaves (saturated), for bounded listings.
  std::uint64_t min_bytes = 0;
  std::uint64_t numeric_leaves = 0;
};

struct MsgSchema {
  std::vector<MsgType> types;  // types[0] is the root
  std::unordered_map<std::string, int> by_name;  // normalised name -> index
  // Index of a normalised type name, or -1.
  int Find(const std::string& name) const;
  // Numeric leaf paths of the root ("header.stamp.sec", "twist.linear.x",
  // "pose.covariance[0..35]"), at most `max` of them (the walk visits only
  // subtrees that have leaves, so it costs O(max x depth) whatever the type).
  std::vector<std::string> NumericPaths(std::size_t max = kMaxListedPaths * 50) const;
  // "a, b, c, ... and 1234 more": the first kMaxListedPaths paths, for messages.
  std::string NumericPathListing() const;
  // True when the root has `header` of type std_msgs/Header whose stamp is a
  // builtin_interfaces/Time of int32 sec and uint32 nanosec.
  bool HasHeader() const;
};

// "geometry_msgs/msg/Twist" -> "geometry_msgs/Twist".
std::string NormaliseTypeName(const std::string& name);

// Parses `text` (the definition of `root_type` and its dependencies).
// Dependencies that are not defined in the text fall back to the built-in
// definitions (builtin_interfaces/Time and Duration, std_msgs/Header and the
// geometry_msgs / nav_msgs types of BuiltinDefinition). Throws
// std::invalid_argument naming the line ("line 3: ...") for a malformed
// field and for a type that is used but defined nowhere.
MsgSchema ParseRos2Msg(const std::string& root_type, const std::string& text);

// The ros2msg text of a few standard types, for bags that carry no
// definitions (rosbag2's sqlite3 storage before Iron): geometry_msgs/msg/
// Twist, TwistStamped, TwistWithCovariance(Stamped), Vector3, Pose, Point,
// Quaternion, PoseWithCovariance; nav_msgs/msg/Odometry; std_msgs/msg/Header;
// builtin_interfaces/msg/Time. "" when unknown.
std::string BuiltinDefinition(const std::string& type);

// Reads chosen numeric fields of CDR messages of one type. Compiled once
// from the schema and the field paths ("twist.twist.linear.x", array
// elements as "covariance[3]"); Extract then walks each message, skipping
// what is not wanted, and stops after the last wanted field.
class CdrFieldReader {
 public:
  // Throws std::invalid_argument naming the path and the numeric fields the
  // type has when a path does not lead to a numeric primitive.
  CdrFieldReader(const MsgSchema& schema, const std::vector<std::string>& paths);

  // values[i] = paths[i] of the message (integers exactly; bool as 0 / 1).
  // Returns false with *error ("byte 52: ...") when the data are too short,
  // the encapsulation is not plain CDR, or a length is impossible.
  bool Extract(const std::uint8_t* data, std::size_t size, double* values, std::string* error) const;

  std::size_t size() const { return slots_; }

  struct Node;  // the compiled tree (cdr.cc)

 private:
  const MsgSchema* schema_;
  std::vector<Node> nodes_;  // nodes_[0]: the root type
  std::size_t slots_ = 0;
};

// The strings of the root type's string-array field `field` of one CDR
// message (sensor_msgs/JointState's `name`). False with *error when the
// field is not an array of strings or the data are bad.
bool ExtractStrings(const MsgSchema& schema, const std::string& field, const std::uint8_t* data, std::size_t size,
                    std::vector<std::string>* out, std::string* error);

struct CdrFieldReader::Node {
  struct Want {
    int field = 0;          // index in the type's fields
    std::int64_t element = -1;  // array element, -1 for a scalar field
    int child = -1;         // node index for a message-typed field
    int slot = -1;          // output slot for a primitive leaf
  };
  int type = 0;
  std::vector<Want> wants;  // sorted by field, then element
};

}  // namespace cleggtune::bag
