# ROS 2 parameters of a smc controller node: SMC picked from results/robust_paper (the knee, front row 163).
# Everything the law and its task need (docs/deploy.md): the controller's keys as in a study's controllers[]
# entry and sample_time (the study's simulation.sample_time), then the study's key paths (plant.*, reference.*,
# limits when set). SI units, angles in rad (reference.tilt_deg in deg).
# Load with: ros2 run <package> <executable> --ros-args --params-file <this file>
# The reference starts at the end effector's initial position, the forward kinematics of
# plant.initial_state: h0 = [0.4835533905932738, 0.0, 0.6000000000000001] m.
smc_controller:
  ros__parameters:
    controller_name: SMC
    controller_type: smc
    lambda1: 19.2512758466  # 1/s
    kD: 0.100004175319  # m/s
    delta: 1.99999999993  # m
    reset_filter_window: 5  # samples
    sigma_min: 0.001
    damping: 0.01  # m
    sample_time: 0.01  # s
    plant:
      l1: 0.4  # m
      l2: 0.25  # m
      l3: 0.25  # m
      lm: 0.2  # m
      a: 0.13  # m
      b: 0.13  # m
      initial_state:
        x: 0.0  # m
        y: 0.0  # m
        psi: 0.0  # rad
        u: 0.0  # m/s
        omega: 0.0  # rad/s
        theta: [0.0, 0.7853981633974483, -1.5707963267948966]  # rad
    reference:
      type: inclined_square
      side: 1.0  # m
      tilt_deg: 20.0  # deg
      edge_time: 10.0  # s
