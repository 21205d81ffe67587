# A synthetic identification experiment on the paper's platform:
# `cleggtune excite studies/excite_platform.yaml` writes data/platform.csv, the
# example log that studies/identify_platform.yaml fits. Paths are relative to
# this file. Column names as a ROS bag export would have them.
name: excite_platform
output: ../data/platform.csv
columns: {t: time, u_ref: cmd_vel.linear.x, omega_ref: cmd_vel.angular.z,
          u: odom.twist.linear.x, omega: odom.twist.angular.z}
precision: 7                      # significant digits of the velocities
plant:                            # the truth (or `plant: path/to/identified.yaml`)
  B: [0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768]
excitation:
  duration: 60                    # s
  sample_time: 0.02               # s (50 Hz odometry)
  jitter: 0.002                   # s, time stamps k Ts + U(-jitter, jitter)
  seed: 1                         # excitation levels and jitter
  initial_state: {u: 0, omega: 0}
  # Forward speed around 0.3 m/s: a multisine over the platform's bandwidth
  # (B4 / (2 pi B1) ~ 0.6 Hz).
  u_ref: {type: multisine, amplitude: 0.5, offset: 0.3, f_min: 0.05, f_max: 1.5, components: 12}
  # Turning: a PRBS, +-1 rad/s, 0.4 s bit time.
  omega_ref: {type: prbs, amplitude: 1.0, period: 0.4, prbs_order: 9}
  substeps: 20                    # RK4 substeps per sample interval
noise:
  relative: true                  # std as a fraction of the noise-free signal's RMS
  u_std: 0.01
  omega_std: 0.01
  outlier_fraction: 0.01          # odometry glitches: 1 % of the samples of each output
  outlier_amplitude: 1.0          # ... off by 0.5..1 x RMS
  seed: 2
