# my_robot_identify.yaml
name: my_robot
logs:
  - path: my_robot_bag                          # a bag directory, a .mcap, a .db3, or a CSV
    topics: {command: /cmd_vel, odometry: /odom}
    window: [1, 59]                             # optional: seconds from the first command
identification: {loss: huber}
