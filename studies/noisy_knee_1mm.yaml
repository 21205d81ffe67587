# studies/noisy_knee.yaml under 1 mm of position noise; the regularised
# variants with a deadband of 0.1 m/s (3.5 std of the filtered error
# derivative's noise at 1 mm) and a dwell of 0.5 s.
# Run: cleggtune simulate studies/noisy_knee_1mm.yaml --json
name: noisy_knee_1mm
scenario: noisy_knee.yaml
noise: {position_std: 1.0e-3, seed: 1}
controllers:
  - {name: SMC robust knee, type: smc, lambda1: 19.3804850944, kD: 0.100000000267, delta: 1.9999731271}
  - {name: SMC+Clegg robust knee, type: smc_clegg, lambda1: 18.4640453908, kD: 0.1, delta: 2, K_Cl: 3.51717531504e-19}
  - {name: SMC+Clegg robust knee regularised, type: smc_clegg, lambda1: 18.4640453908, kD: 0.1, delta: 2,
     K_Cl: 3.51717531504e-19, reset_deadband: 0.1, reset_dwell: 0.5}
  - {name: SMC+Clegg family knee, type: smc_clegg, lambda1: 18.3154183014, kD: 0.100444189384, delta: 1.82039029082,
     K_Cl: 0.969199510161}
  - {name: SMC+Clegg family knee regularised, type: smc_clegg, lambda1: 18.3154183014, kD: 0.100444189384,
     delta: 1.82039029082, K_Cl: 0.969199510161, reset_deadband: 0.1, reset_dwell: 0.5}
