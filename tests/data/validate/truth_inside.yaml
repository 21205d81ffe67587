# Truth of the closed-loop fixture inside.mcap (tests/data/validate/README.md): the
# SMC+Clegg knee of results/robust_paper_pick/smc_clegg_knee.yaml (its controller,
# task, sample time and duration) on exactly the model under test,
# results/identify_platform/identified.yaml (its B, its input_delay 0). No disturbance
# pulse (a robot's run has none) and no measurement noise.
# Run: cleggtune simulate tests/data/validate/truth_inside.yaml --out <dir>   (make_fixtures.sh does)
name: truth_inside
plant:
  l1: 0.4  # m
  l2: 0.25  # m
  l3: 0.25  # m
  lm: 0.2  # m
  a: 0.13  # m
  b: 0.13  # m
  B: [0.2603100647459039, 0.2507550010375415, -0.0005110327386593449, 0.9965472456756024, 0.0006719776477073509, 1.0778201434291335]  # SI units (m, s, rad)
  input_delay: 0  # s
  platform: dynamic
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
disturbances: []
noise: {position_std: 0, seed: 1}
limits: null  # m/s, rad/s x4
controllers:
  - {name: SMC+Clegg, type: smc_clegg, lambda1: 18.4640453908, kD: 0.1, delta: 2, K_Cl: 3.51717531504e-19, reset_filter_window: 5, sigma_min: 0.001, damping: 0.01}
