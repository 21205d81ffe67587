# The knee gains of each tuned front next to the configured gains, on the
# study's scenario: cleggtune simulate results/reset_family_compensated/knee.yaml
# Fully resolved study config (every default written out); cleggtune reads it back.
name: reset_family_compensated_knee
plant:
  l1: 0.4  # m
  l2: 0.25  # m
  l3: 0.25  # m
  lm: 0.2  # m
  a: 0.13  # m
  b: 0.13  # m
  B: [0.2604, 0.2509, -0.000499, 0.9965, 0.00263, 1.0768]  # SI units (m, s, rad)
  platform: compensated
  velocity_loop_gain: 20  # 1/s
  initial_state: {x: 0, y: 0, psi: 0, u: 0, omega: 0, theta: [0, 0.7853981633974483, -1.5707963267948966]}  # m, rad, m/s, rad/s
simulation:
  sample_time: 0.01  # s
  duration: 40  # s
  divergence_error: 2  # m
  max_samples: 100000000
  integrator: {method: erk, rtol: 1.0e-08, atol: 1.0e-10, max_steps: 100000}
reference:
  type: inclined_square
  side: 1  # m
  tilt_deg: 20  # deg
  edge_time: 10  # s
disturbances:
  - {start: 15, end: 15.5, input: [0.3, 0.5, 0.3, -0.3, 0.3]}
noise: {position_std: 0, seed: 1}
limits: null  # m/s, rad/s x4
controllers:
  - {name: SMC, type: smc, lambda1: 28, kD: 11.5, delta: 0.8, reset_filter_window: 5, sigma_min: 0.001, damping: 0.01}
  - {name: SMC+Clegg, type: smc_clegg, lambda1: 28, kD: 11.5, delta: 0.8, K_Cl: 0.5, reset_filter_window: 5, sigma_min: 0.001, damping: 0.01}
  - {name: SMC+FORE, type: smc_reset, lambda1: 28, kD: 11.5, delta: 0.8, K_Cl: 0.5, pole: 2, gamma: 0, reset_filter_window: 5, sigma_min: 0.001, damping: 0.01}
  - {name: SMC+partial, type: smc_reset, lambda1: 28, kD: 11.5, delta: 0.8, K_Cl: 0.5, pole: 0, gamma: 0.5, reset_filter_window: 5, sigma_min: 0.001, damping: 0.01}
  - {name: STA, type: sta, lambda1: 10, k1: 1, k2: 0.5, delta: 0.5, reset_filter_window: 5, sigma_min: 0.001, damping: 0.01}
  - {name: STA+reset, type: sta_reset, lambda1: 10, k1: 1, k2: 0.5, delta: 0.5, K_Cl: 0.5, pole: 0, gamma: 0, reset_filter_window: 5, sigma_min: 0.001, damping: 0.01}
  - {name: "SMC knee", type: smc, lambda1: 15.1798988425, kD: 1.29663804537, delta: 0.793667420849, reset_filter_window: 5, sigma_min: 0.001, damping: 0.01}
  - {name: "SMC+Clegg knee", type: smc_clegg, lambda1: 13.9626588156, kD: 0.100241894504, delta: 2, K_Cl: 1, reset_filter_window: 5, sigma_min: 0.001, damping: 0.01}
  - {name: "SMC+FORE knee", type: smc_reset, lambda1: 12.5491592382, kD: 0.102910264284, delta: 1.99610817717, K_Cl: 0.99558019463, pole: 49.9922623256, gamma: 0, reset_filter_window: 5, sigma_min: 0.001, damping: 0.01}
  - {name: "SMC+partial knee", type: smc_reset, lambda1: 11.0304338158, kD: 0.1, delta: 2, K_Cl: 1, pole: 0, gamma: 0.0850872854758, reset_filter_window: 5, sigma_min: 0.001, damping: 0.01}
  - {name: "STA knee", type: sta, lambda1: 6.70391545572, k1: 0.0100005550366, k2: 0, delta: 2, reset_filter_window: 5, sigma_min: 0.001, damping: 0.01}
  - {name: "STA+reset knee", type: sta_reset, lambda1: 12.1314901709, k1: 0.0100135132775, k2: 0, delta: 1.9999885848, K_Cl: 0.997764451805, pole: 13.319238646, gamma: 0.56637063171, reset_filter_window: 5, sigma_min: 0.001, damping: 0.01}
