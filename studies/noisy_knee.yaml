# Knees of tuned fronts under measurement noise, with and without the reset
# rule's regularisation (docs/reset_family.md, "Under measurement noise"):
# the paper's scenario with 0.2 mm of Gaussian noise on each measured
# end-effector coordinate (studies/noisy_knee_1mm.yaml: 1 mm).
#
# - "SMC robust knee", "SMC+Clegg robust knee": the knees `pick` gives on
#   results/robust_paper (results/robust_paper_pick/*_knee.yaml), gains copied
#   (its SMC+Clegg knee has K_Cl = 3.5e-19: the reset integral has no weight);
# - "SMC+Clegg family knee": the SMC+Clegg knee of results/reset_family
#   (K_Cl 0.97: the reset integral carries the surface's memory);
# - "... regularised": the same gains with a deadband of 20 mm/s (3.5 std of
#   the noise in the filtered error derivative at 0.2 mm) and a dwell of 0.5 s.
#
# Run: cleggtune simulate studies/noisy_knee.yaml --json
name: noisy_knee
scenario: paper.yaml
noise: {position_std: 2.0e-4, seed: 1}
controllers:
  - {name: SMC robust knee, type: smc, lambda1: 19.3804850944, kD: 0.100000000267, delta: 1.9999731271}
  - {name: SMC+Clegg robust knee, type: smc_clegg, lambda1: 18.4640453908, kD: 0.1, delta: 2, K_Cl: 3.51717531504e-19}
  - {name: SMC+Clegg robust knee regularised, type: smc_clegg, lambda1: 18.4640453908, kD: 0.1, delta: 2,
     K_Cl: 3.51717531504e-19, reset_deadband: 0.02, reset_dwell: 0.5}
  - {name: SMC+Clegg family knee, type: smc_clegg, lambda1: 18.3154183014, kD: 0.100444189384, delta: 1.82039029082,
     K_Cl: 0.969199510161}
  - {name: SMC+Clegg family knee regularised, type: smc_clegg, lambda1: 18.3154183014, kD: 0.100444189384,
     delta: 1.82039029082, K_Cl: 0.969199510161, reset_deadband: 0.02, reset_dwell: 0.5}
