# A small recipe for CI (tests/tuning and studies/pareto_ci.yaml): the same
# search space and objectives as iae_tvu.yaml with a budget of a few hundred (500)
# evaluations per controller, with the classic search (the faster one per
# evaluation: it keeps the CI study's many runs short; tests/tuning runs the
# surrogate search on the same scenario with front.search: surrogate).
name: ci_small
gains:
  lambda1: {min: 1, max: 40, scale: log}
  kD:      {min: 0.1, max: 20, scale: log}
  delta:   {min: 0.05, max: 2, scale: log}
  K_Cl:    {min: 0, max: 1, scale: linear}
objectives: [IAE, TVu]
constraints: [{metric: max_error, max: 0.2}]
front: {search: classic, method: epsilon_constraint, points: 8}
budget: {evaluations: 500, seconds: 60, starts: 2}
seed: 1
threads: 0
