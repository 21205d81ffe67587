# Step 7 of the robot-to-gains path (README): did the robot do what the tool predicted?
# The picked SMC+Clegg knee ran on the robot (here: the recording tests/data/validate/outside.mcap,
# made on a simulated robot whose B1, B2 are 1.2 x the model's, with a 0.06 s latency the model lacks); validate compares each metric of
# the recording with the prediction from its initial state and the band over the model's uncertainty.
# Run: cleggtune validate studies/validate_outside.yaml   (results/validate_outside/, docs/validate.md)
name: validate_outside
# The picked study: the controller that ran and its task (reference, sample time, duration, limits).
scenario: ../tests/data/validate/knee_controller.yaml
# The model under test: B, its covariance (the band) and its input delay.
plant: ../results/identify_platform/identified.yaml
# The robot's run had no disturbance pulse (any study key overrides the picked study's).
disturbances: []
controller: SMC+Clegg
task: {start: first_command}
band: {samples: 32, quantiles: [0.05, 0.95]}
logs:
  # The default topics: /odom, /joint_states (joint1..3), /cmd_vel, /arm_controller/commands, /ee_target.
  - path: ../tests/data/validate/outside.mcap
