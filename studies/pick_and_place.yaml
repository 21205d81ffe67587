# A user's own task: a pick-and-place path of the end effector given as
# waypoints, on a robot with wheel-speed and joint-velocity limits (see
# docs/model.md, "The reference" and "Input limits").
# Run: cleggtune simulate studies/pick_and_place.yaml
#      cleggtune simulate studies/pick_and_place.yaml --out /tmp/pick --plot
name: pick_and_place              # results go to results/pick_and_place/
simulation:
  sample_time: 0.01               # Ts (s)
  duration: 30                    # s: the path ends at 18 s, then holds (and the loop settles)
  integrator: {method: erk}
reference:
  type: waypoints                 # inclined_square | waypoints | from_log
  interpolation: pchip            # pchip (C1, no overshoot) | linear | cubic
  # [t (s), x, y, z (m)] of the end effector, absolute. The default plant's
  # end effector starts at [0.48355, 0, 0.6]: the path starts there.
  # (The same rows in a CSV with the header t,x,y,z: `file: pick.csv`.)
  points:
    - [0, 0.48355, 0, 0.6]        # start, at rest
    - [1, 0.48355, 0, 0.6]
    - [4, 0.8, 0.3, 0.55]         # above the pick point
    - [5, 0.8, 0.3, 0.42]         # down
    - [6, 0.8, 0.3, 0.42]         # grip (a dwell: equal points stay still)
    - [7, 0.8, 0.3, 0.55]         # lift
    - [11, 0.9, -0.4, 0.55]       # above the place point
    - [12, 0.9, -0.4, 0.42]       # down
    - [13, 0.9, -0.4, 0.42]       # release
    - [14, 0.9, -0.4, 0.55]       # lift
    - [18, 0.48355, 0, 0.6]       # home
# No `disturbances:`: none on a user's path (the paper's pulse belongs to its square).
limits:
  wheel_speed: 4                  # rad/s per wheel: (u, omega) scaled together beyond it
  wheel_radius: 0.1               # m
  track_width: 0.4                # m
  joint_velocity: 0.5             # rad/s, each joint clipped
controllers:
  - {name: SMC, type: smc, lambda1: 10, kD: 1, delta: 0.2}
  - {name: SMC+Clegg, type: smc_clegg, lambda1: 10, kD: 1, delta: 0.2, K_Cl: 0.5}
