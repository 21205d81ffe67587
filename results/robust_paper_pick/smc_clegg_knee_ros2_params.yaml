# ROS 2 parameters of a smc_clegg controller node: SMC+Clegg picked from results/robust_paper (the knee, front row 88).
# Units: lambda1 1/s, kD m/s, delta m, sample_time s (the controller's period Ts).
# Load with: ros2 run <package> <executable> --ros-args --params-file <this file>
smc_clegg_controller:
  ros__parameters:
    controller_type: smc_clegg
    lambda1: 18.4640453908
    kD: 0.1
    delta: 2.0
    K_Cl: 3.51717531504e-19
    reset_filter_window: 5
    sigma_min: 0.001
    damping: 0.01
    sample_time: 0.01
