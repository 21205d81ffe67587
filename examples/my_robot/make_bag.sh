#!/usr/bin/env bash
# The example recording of README's "From your robot to gains on your robot":
# a rosbag2 bag directory as `ros2 bag record -s mcap -o my_robot_bag /cmd_vel
# /odom` writes it (metadata.yaml + my_robot_bag_0.mcap). The MCAP file is
# tests/data/bags/latency_72ms.mcap, written by tests/data/bags/make_fixtures.mjs
# with the npm MCAP and ROS 2 CDR libraries (an independent writer): a
# simulated platform with the paper's B1..B6, commanded on /cmd_vel at ~20 Hz
# for 60 s, measured on /odom at ~50 Hz with noise, and a 72-ms command
# latency (tests/data/bags/fixtures.json, "latency", has the truth).
# metadata.yaml is written here from those known counts and stamps, with the
# version-5 keys rosbag2 writes. Usage: examples/my_robot/make_bag.sh
set -euo pipefail
cd "$(dirname "$0")"
dir=my_robot_bag
name=${dir}_0.mcap
rm -rf "$dir"
mkdir -p "$dir"
cp ../../tests/data/bags/latency_72ms.mcap "$dir/$name"
start=1700000000123456789   # the first command's stamp (fixtures.json: latency.first_command_ns)
duration=59993002276        # to the last odometry stamp, 1700000060116459065
commands=1200
odometry=3000
qos='"- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n  avoid_ros_namespace_conventions: false"'
cat > "$dir/metadata.yaml" <<YAML
rosbag2_bagfile_information:
  version: 5
  storage_identifier: mcap
  duration:
    nanoseconds: $duration
  starting_time:
    nanoseconds_since_epoch: $start
  message_count: $((commands + odometry))
  topics_with_message_count:
    - topic_metadata:
        name: /cmd_vel
        type: geometry_msgs/msg/Twist
        serialization_format: cdr
        offered_qos_profiles: $qos
      message_count: $commands
    - topic_metadata:
        name: /odom
        type: nav_msgs/msg/Odometry
        serialization_format: cdr
        offered_qos_profiles: $qos
      message_count: $odometry
  compression_format: ""
  compression_mode: ""
  relative_file_paths:
    - $name
  files:
    - path: $name
      starting_time:
        nanoseconds_since_epoch: $start
      duration:
        nanoseconds: $duration
      message_count: $((commands + odometry))
YAML
