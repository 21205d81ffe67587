rosbag2_bagfile_information:
  version: 5
  storage_identifier: mcap
  duration:
    nanoseconds: 59993002276
  starting_time:
    nanoseconds_since_epoch: 1700000000123456789
  message_count: 4200
  topics_with_message_count:
    - topic_metadata:
        name: /cmd_vel
        type: geometry_msgs/msg/Twist
        serialization_format: cdr
        offered_qos_profiles: "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n  avoid_ros_namespace_conventions: false"
      message_count: 1200
    - topic_metadata:
        name: /odom
        type: nav_msgs/msg/Odometry
        serialization_format: cdr
        offered_qos_profiles: "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n  avoid_ros_namespace_conventions: false"
      message_count: 3000
  compression_format: ""
  compression_mode: ""
  relative_file_paths:
    - my_robot_bag_0.mcap
  files:
    - path: my_robot_bag_0.mcap
      starting_time:
        nanoseconds_since_epoch: 1700000000123456789
      duration:
        nanoseconds: 59993002276
      message_count: 4200
