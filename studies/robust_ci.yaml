# A small robust tuning study for CI (seconds on two cores): the paper's
# scenario cut to its first 3 s with the disturbance moved into it, the small
# recipe with a cut budget, and every candidate run on 4 plant samples of B
# (10 % standard deviation on each B_i). Run: cleggtune tune studies/robust_ci.yaml
name: robust_ci
scenario: paper.yaml
simulation: {duration: 3}
disturbances:
  - {start: 1.0, end: 1.2, input: [0.3, 0.5, 0.3, -0.3, 0.3]}
tuning:
  include: ../tuning/ci_small.yaml
  front: {search: classic, method: epsilon_constraint, points: 4}
  budget: {evaluations: 80, seconds: 60, starts: 1}
  robust:
    samples: 4
    seed: 3
    plant_uncertainty:
      B_std: [0.026, 0.025, 5.0e-5, 0.1, 0.0003, 0.1]   # ~10 % of the paper's B
    statistic: max
tune: [SMC, SMC+Clegg]
