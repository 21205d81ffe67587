# A robustness check of studies/reset_family.yaml: the same six controllers
# and scenario (dynamic platform), each search box ten times wider at both
# ends, so that a front that presses on a bound of the default box can go on.
# If a controller's advantage in reset_family.yaml came from the box, it
# fades here (docs/reset_family.md, "Wider boxes").
# Run: cleggtune tune studies/reset_family_wide.yaml     (results/reset_family_wide/)
name: reset_family_wide
scenario: paper.yaml
tuning:
  include: ../tuning/reset_family.yaml
  gains:
    lambda1: {min: 0.1, max: 400, scale: log}           # 1/s
    kD:      {min: 0.001, max: 200, scale: log}         # m/s
    delta:   {min: 0.005, max: 20, scale: log}          # m
    K_Cl:    {min: 0, max: 1, scale: linear}
    pole:    {min: 0.005, max: 500, scale: log, zero: true}   # 1/s
    gamma:   {min: -1, max: 1, scale: linear}
    k1:      {min: 0.001, max: 300, scale: log}         # m^1/2/s
    k2:      {min: 0.001, max: 300, scale: log, zero: true}   # m/s^2
controllers:
  - {name: SMC, type: smc, lambda1: 28, kD: 11.5, delta: 0.8}
  - {name: SMC+Clegg, type: smc_clegg, lambda1: 28, kD: 11.5, delta: 0.8, K_Cl: 0.5}
  - {name: SMC+FORE, type: smc_reset, lambda1: 28, kD: 11.5, delta: 0.8, K_Cl: 0.5, pole: 2, gamma: 0}
  - {name: SMC+partial, type: smc_reset, lambda1: 28, kD: 11.5, delta: 0.8, K_Cl: 0.5, pole: 0, gamma: 0.5}
  - {name: STA, type: sta, lambda1: 10, k1: 1, k2: 0.5, delta: 0.5}
  - {name: STA+reset, type: sta_reset, lambda1: 10, k1: 1, k2: 0.5, delta: 0.5, K_Cl: 0.5, pole: 0, gamma: 0}
