# Identify the platform parameters B1..B6 from logs:
# `cleggtune identify studies/identify_platform.yaml` writes
# results/identify_platform/. The log is data/platform.csv, written by
# `cleggtune excite studies/excite_platform.yaml` (so the truth is known and
# given as reference_B). Paths are relative to this file.
name: identify_platform
logs:
  - path: ../data/platform.csv
    columns: {t: time, u_ref: cmd_vel.linear.x, omega_ref: cmd_vel.angular.z,
              u: odom.twist.linear.x, omega: odom.twist.angular.z}
identification:
  initial: equation_error         # or a list of 6 values
  derivative: {window: 10, order: 2}   # Savitzky-Golay for the equation-error start
  loss: huber                     # none | huber | cauchy
  loss_scale: auto                # 1.345 x the robust noise scale of each output; or a number (m/s, rad/s)
  weights: auto                   # 1 / noise scale per output; or [w_u, w_omega]
  validation_fraction: 0.3        # the last 30 % of each log
  input_hold: zoh                 # zoh | linear
  initial_state: estimate         # estimate u(t0), omega(t0) per log | measured
  bounds:                         # defaults: B1, B2, B4, B6 >= 1e-6; B3, B5 free
    B1: {min: 1.0e-6}
    B2: {min: 1.0e-6}
  max_step: 0.0025                # s, RK4 step bound of the simulation
  max_iterations: 100
  max_condition: 1.0e8            # identifiability limit on the scaled Jacobian
  # The log was written by `cleggtune excite` with no latency, so the delay is
  # fixed at its known 0 (as reference_B states the known B): the committed B
  # and covariance, which robust_paper draws from, stay those of a 6 x 6 fit.
  # `input_delay: estimate` (the default) finds 0.14 ms, std 0.13 ms, on it.
  input_delay: 0                  # s; or estimate (within input_delay_bounds)
  reference_B: [0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768]   # the truth of the synthetic log
plots: true
