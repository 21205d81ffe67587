# Short noisy fronts (IAE against TVu) of SMC and SMC+Clegg on the paper's
# scenario under 0.2 mm of position noise (one noise sequence, noise.seed 1:
# the same for every candidate), 300 evaluations per controller, and
# SMC+Clegg searching the reset rule's regularisation too.
# (docs/reset_family.md, "Under measurement noise")
# Run: cleggtune tune studies/noisy_fronts.yaml         (results/noisy_fronts/, ~1 min on 2 cores)
name: noisy_fronts
scenario: paper.yaml
noise: {position_std: 2.0e-4, seed: 1}
controllers:
  - {name: SMC, type: smc, lambda1: 28, kD: 11.5, delta: 0.8}
  - {name: SMC+Clegg, type: smc_clegg, lambda1: 28, kD: 11.5, delta: 0.8, K_Cl: 0.5}
  - {name: SMC+Clegg regularised, type: smc_clegg, lambda1: 28, kD: 11.5, delta: 0.8, K_Cl: 0.5}
tuning:
  include: ../tuning/iae_tvu.yaml
  gains_by_controller:
    SMC+Clegg regularised: [lambda1, kD, delta, K_Cl, reset_dwell, reset_deadband]
  budget: {evaluations: 300, seconds: 900, starts: 4}
tune: [SMC, SMC+Clegg, SMC+Clegg regularised]
