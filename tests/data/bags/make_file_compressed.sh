#!/usr/bin/env bash
# rosbag2's file compression (`ros2 bag record --compression-mode file
# --compression-format zstd`): every storage file is one zstd stream, named
# <file>.zstd, and metadata.yaml says compression_mode: FILE. The stream is
# written here by the zstd command-line tool (an independent writer, as
# rosbag2's zstd compressor is one), from storage files written by
# make_fixtures.mjs / make_db3.py; metadata.yaml as rosbag2 writes it (version
# 5 keys), with one topic the recorder subscribed to that got no message
# (/tf, message_count 0), which a bag directory must list as `ros2 bag info`
# does. Usage: ./make_file_compressed.sh (in tests/data/bags).
set -euo pipefail
cd "$(dirname "$0")"
qos='"- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n  avoid_ros_namespace_conventions: false"'
write() {  # write DIR STORAGE SOURCE_FILE FILE_NAME CMD_COUNT ODOM_COUNT
  local dir=$1 storage=$2 source=$3 name=$4
  rm -rf "$dir"
  mkdir -p "$dir"
  zstd -q -19 --no-progress -o "$dir/$name.zstd" "$source"
  cat > "$dir/metadata.yaml" <<YAML
rosbag2_bagfile_information:
  version: 5
  storage_identifier: $storage
  duration:
    nanoseconds: 1993401991
  starting_time:
    nanoseconds_since_epoch: 1700000000123456789
  message_count: $(($5 + $6))
  topics_with_message_count:
    - topic_metadata:
        name: /cmd_vel
        type: geometry_msgs/msg/Twist
        serialization_format: cdr
        offered_qos_profiles: $qos
      message_count: $5
    - topic_metadata:
        name: /odom
        type: nav_msgs/msg/Odometry
        serialization_format: cdr
        offered_qos_profiles: $qos
      message_count: $6
    - topic_metadata:
        name: /tf
        type: tf2_msgs/msg/TFMessage
        serialization_format: cdr
        offered_qos_profiles: $qos
      message_count: 0
  compression_format: zstd
  compression_mode: FILE
  relative_file_paths:
    - $name.zstd
  files:
    - path: $name.zstd
      starting_time:
        nanoseconds_since_epoch: 1700000000123456789
      duration:
        nanoseconds: 1993401991
      message_count: $(($5 + $6))
YAML
}
write short_file_zstd_mcap mcap short_lz4.mcap short_file_zstd_mcap_0.mcap 40 100
write short_file_zstd_db3 sqlite3 short_sqlite/short_sqlite_0.db3 short_file_zstd_db3_0.db3 40 100
