name: iae_tvu
gains:
  lambda1: {min: 1, max: 40, scale: log}
  kD: {min: 0.1, max: 20, scale: log}
  delta: {min: 0.05, max: 2, scale: log}
  K_Cl: {min: 0, max: 1, scale: linear}
objectives: [IAE, TVu]
constraints:
  - {metric: max_error, max: 0.2}
front: {search: surrogate, method: epsilon_constraint, points: 15}
budget: {evaluations: 3000, seconds: 120, starts: 4}
seed: 1
early_stop: true
threads: 0
