name: reset_family
gains: null  # each controller type's default search space
gains_by_controller:
  SMC+FORE: [lambda1, kD, delta, K_Cl, pole]
  SMC+partial: [lambda1, kD, delta, K_Cl, gamma]
objectives: [IAE, TVu]
constraints:
  - {metric: max_error, max: 0.2}
front: {search: classic, method: epsilon_constraint, points: 15}
budget: {evaluations: 3000, seconds: 900, starts: 4}
seed: 1
early_stop: true
threads: 0
