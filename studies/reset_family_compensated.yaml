# The reset-family comparison of studies/reset_family.yaml on the compensated
# platform: an inner velocity loop (gain kv = 20 1/s, the plant's own B) in
# front of the platform dynamics, so the platform follows the commanded
# velocities closely. Everything else as in reset_family.yaml.
# Run:     cleggtune tune studies/reset_family_compensated.yaml --overwrite   (replaces the committed results/reset_family_compensated/)
# Compare: cleggtune compare results/reset_family results/reset_family_compensated --out results/reset_family_comparison
name: reset_family_compensated
scenario: paper.yaml
plant: {platform: compensated, velocity_loop_gain: 20}
tuning: ../tuning/reset_family.yaml
controllers:
  # lambda1 (1/s), kD (m/s), delta (m), K_Cl (0..1), pole (1/s), gamma (-1..1),
  # k1 (m^1/2/s), k2 (m/s^2).
  - {name: SMC, type: smc, lambda1: 28, kD: 11.5, delta: 0.8}
  - {name: SMC+Clegg, type: smc_clegg, lambda1: 28, kD: 11.5, delta: 0.8, K_Cl: 0.5}
  - {name: SMC+FORE, type: smc_reset, lambda1: 28, kD: 11.5, delta: 0.8, K_Cl: 0.5, pole: 2, gamma: 0}
  - {name: SMC+partial, type: smc_reset, lambda1: 28, kD: 11.5, delta: 0.8, K_Cl: 0.5, pole: 0, gamma: 0.5}
  - {name: STA, type: sta, lambda1: 10, k1: 1, k2: 0.5, delta: 0.5}
  - {name: STA+reset, type: sta_reset, lambda1: 10, k1: 1, k2: 0.5, delta: 0.5, K_Cl: 0.5, pole: 0, gamma: 0}
