# Platform parameters B1..B6 (SPEC §1, eq. 9) identified by `cleggtune identify`
# from study 'identify_platform' on 2026-12-16 (cleggtune 0.1.0).
# Use it in a study with `plant: path/to/identified.yaml` (or {include: ..., key: value}).
usable: true
plant:
  B: [0.2603100647459039, 0.2507550010375415, -0.0005110327386593449, 0.9965472456756024, 0.0006719776477073509, 1.0778201434291335]
identification:
  study: identify_platform
  std: [0.00033399444682783027, 0.00010736258802305135, 0.00024021311018400577, 0.00040612151472207964, 0.0022369683462137913, 0.0007201735843738704]
  identifiable: [true, true, true, true, true, true]
  fit_percent: {u: 84.80742786835785, omega: 90.89360336778381}
  termination: CONVERGENCE
  logs:
    - data/platform.csv
