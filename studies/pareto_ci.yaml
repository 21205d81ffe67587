# A short tuning study for CI (under a minute on two cores): the paper's
# scenario cut to its first 10 s, with the disturbance moved into it, and
# the small recipe. Run: cleggtune tune studies/pareto_ci.yaml
name: pareto_ci
scenario: paper.yaml
simulation: {duration: 10}
disturbances:
  - {start: 5.0, end: 5.5, input: [0.3, 0.5, 0.3, -0.3, 0.3]}
tuning: ../tuning/ci_small.yaml
tune: [SMC, SMC+Clegg]
