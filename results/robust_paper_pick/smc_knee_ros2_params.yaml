# ROS 2 parameters of a smc controller node: SMC picked from results/robust_paper (the knee, front row 170).
# Units: lambda1 1/s, kD m/s, delta m, sample_time s (the controller's period Ts).
# Load with: ros2 run <package> <executable> --ros-args --params-file <this file>
smc_controller:
  ros__parameters:
    controller_type: smc
    lambda1: 19.3804850944
    kD: 0.100000000267
    delta: 1.9999731271
    reset_filter_window: 5
    sigma_min: 0.001
    damping: 0.01
    sample_time: 0.01
