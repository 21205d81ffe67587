# An independent check value: the default (paper) scenario with the
# gains lambda1 = 10, kD = 1, delta = 0.2, K_Cl = 0.5, platform dynamic.
# Expected: SMC IAE 0.21043, ISE 0.0024525, TVu 28.603, TVu_D 12.973;
#           SMC+Clegg IAE 0.16917, ISE 0.0018497, TVu 25.334, TVu_D 12.138, 246 resets.
# The scenario is written out rather than taken from paper.yaml with
# `scenario:`, so that the check value cannot drift when paper.yaml is edited.
# Run: cleggtune simulate studies/check_value.yaml --json
name: check_value                 # results go to results/check_value/
plant:
  # Geometry (m): link lengths l1..l3, base height lm, point of interest a
  # ahead of the wheel axis, arm offset b.
  l1: 0.4
  l2: 0.25
  l3: 0.25
  lm: 0.2
  a: 0.13
  b: 0.13
  # Platform dynamics of eq. 9 (Martins et al. 2008), B1..B6, SI units (m/s, rad/s).
  B: [0.2604, 0.2509, -4.99e-4, 0.9965, 0.00263, 1.0768]
  platform: dynamic               # dynamic | kinematic | compensated
  velocity_loop_gain: 20          # kv (1/s), used by `compensated` only
  # q0: x, y (m), psi (rad), u (m/s), omega (rad/s), theta1..3 (rad) = [0, pi/4, -pi/2]
  initial_state: {x: 0, y: 0, psi: 0, u: 0, omega: 0, theta: [0, 0.7853981633974483, -1.5707963267948966]}
simulation:
  sample_time: 0.01               # Ts (s)
  duration: 40                    # s (N = 4000 samples)
  divergence_error: 2.0           # m: ||e|| beyond this stops a run as diverged
  # erk (ARKODE Dormand-Prince) is both faster and more accurate here than the
  # default adams (README, "Integrators and speed"), so the shipped studies choose it.
  integrator: {method: erk, rtol: 1.0e-8, atol: 1.0e-10}   # adams | bdf | erk
reference:
  type: inclined_square           # later: waypoints
  side: 1.0                       # m
  tilt_deg: 20                    # deg, tilt of edge 2 out of the x-y plane
  edge_time: 10                   # s per edge
disturbances:                     # added to the applied input U on [start, end) s
  # input: [u (m/s), omega (rad/s), dtheta1..3 (rad/s)]
  - {start: 15.0, end: 15.5, input: [0.3, 0.5, 0.3, -0.3, 0.3]}
noise: {position_std: 0.0, seed: 1}   # m, Gaussian noise on the measured h_ee
limits: null                      # or [u, omega, dth1, dth2, dth3] saturation (m/s, rad/s)
controllers:
  # lambda1 (1/s), kD (m/s), delta (m), K_Cl (reset proportion, 0..1),
  # reset_filter_window (samples of the error-derivative moving average).
  - {name: SMC, type: smc, lambda1: 10, kD: 1, delta: 0.2}
  - {name: SMC+Clegg, type: smc_clegg, lambda1: 10, kD: 1, delta: 0.2, K_Cl: 0.5, reset_filter_window: 5}
