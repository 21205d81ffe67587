# Resolved identification study (every default written out); paths relative to this file.
name: identify_platform
logs:
  - path: "../../data/platform.csv"
    columns: {t: time, u_ref: cmd_vel.linear.x, omega_ref: cmd_vel.angular.z, u: odom.twist.linear.x, omega: odom.twist.angular.z}
    time_unit: auto
identification:
  initial: equation_error
  loss: huber
  loss_scale: auto  # m/s, rad/s
  weights: auto
  validation_fraction: 0.3
  input_hold: zoh
  initial_state: estimate
  bounds:
    B1: {min: 1.0e-06, max: none}
    B2: {min: 1.0e-06, max: none}
    B3: {min: none, max: none}
    B4: {min: 1.0e-06, max: none}
    B5: {min: none, max: none}
    B6: {min: 1.0e-06, max: none}
  derivative: {window: 10, order: 2}
  max_step: 0.0025  # s
  max_iterations: 100
  function_tolerance: 1.0e-12
  gradient_tolerance: 1.0e-14
  parameter_tolerance: 1.0e-12
  max_condition: 1.0e+08
  reference_B: [0.2604, 0.2509, -0.000499, 0.9965, 0.00263, 1.0768]
  fail_if_unidentifiable: false
  min_fit_percent: 50  # %
  residual_max_lag: 25
  accept_correlated_residuals: false
  input_delay: 0  # s
  input_delay_bounds: [0, 0.5]  # s
  input_delay_step: 0  # s
plots: true
