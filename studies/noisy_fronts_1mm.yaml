# studies/noisy_fronts.yaml under 1 mm of position noise, SMC and SMC+Clegg.
# Run: cleggtune tune studies/noisy_fronts_1mm.yaml     (results/noisy_fronts_1mm/, ~1 min on 2 cores)
name: noisy_fronts_1mm
scenario: noisy_fronts.yaml
noise: {position_std: 1.0e-3, seed: 1}
tune: [SMC, SMC+Clegg]
