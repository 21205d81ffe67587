# The paper's open comparison (its future work): other reset elements (FORE,
# partial reset) and super-twisting, each tuned for IAE against TVu on the
# paper's scenario, dynamic platform. The compensated platform is
# studies/reset_family_compensated.yaml.
# Run:     cleggtune tune studies/reset_family.yaml --overwrite   (replaces the committed results/reset_family/)
# Compare: cleggtune compare results/reset_family results/reset_family_compensated --out results/reset_family_comparison
name: reset_family
scenario: paper.yaml         # plant (dynamic), simulation (erk), reference, disturbance of the paper
tuning: ../tuning/reset_family.yaml
# The configured gains are one starting point of each search: the paper's
# gains for the boundary-layer laws, the check-value gains for super-twisting.
controllers:
  # lambda1 (1/s), kD (m/s), delta (m), K_Cl (0..1), pole (1/s), gamma (-1..1),
  # k1 (m^1/2/s), k2 (m/s^2).
  - {name: SMC, type: smc, lambda1: 28, kD: 11.5, delta: 0.8}
  - {name: SMC+Clegg, type: smc_clegg, lambda1: 28, kD: 11.5, delta: 0.8, K_Cl: 0.5}
  - {name: SMC+FORE, type: smc_reset, lambda1: 28, kD: 11.5, delta: 0.8, K_Cl: 0.5, pole: 2, gamma: 0}
  - {name: SMC+partial, type: smc_reset, lambda1: 28, kD: 11.5, delta: 0.8, K_Cl: 0.5, pole: 0, gamma: 0.5}
  - {name: STA, type: sta, lambda1: 10, k1: 1, k2: 0.5, delta: 0.5}
  - {name: STA+reset, type: sta_reset, lambda1: 10, k1: 1, k2: 0.5, delta: 0.5, K_Cl: 0.5, pole: 0, gamma: 0}
