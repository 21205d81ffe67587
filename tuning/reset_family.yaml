# The reset-family comparison (studies/reset_family*.yaml): every controller
# searches its type's default space (`gains: null`), except the two smc_reset
# controllers, which each search one of the reset element's two parameters so
# that the FORE pole and the partial reset are judged separately:
#   SMC+FORE     pole in {0} + [0.05, 50] 1/s (log), gamma fixed at 0 (full reset)
#   SMC+partial  gamma in [-0.5, 1], pole fixed at 0 (the Clegg integrator)
# Both contain SMC+Clegg (pole = 0, gamma = 0) in their space, and SMC+partial
# contains SMC too (gamma = 1: the reset leaves the integral alone).
name: reset_family
gains: null
gains_by_controller:
  SMC+FORE: [lambda1, kD, delta, K_Cl, pole]
  SMC+partial: [lambda1, kD, delta, K_Cl, gamma]
objectives: [IAE, TVu]                       # tracking against control effort, both minimised
constraints: [{metric: max_error, max: 0.2}] # m; diverged runs are infeasible
# The committed comparison (results/reset_family*, docs/reset_family.md) was
# made with the classic search; it is pinned here so that rerunning the
# studies gives those fronts. The surrogate search (the default elsewhere)
# gives fronts that differ in detail (docs/reset_family.md says by how much).
front: {search: classic, method: epsilon_constraint, points: 15}
# Per controller. The evaluation budget, not the time, ends each search (the
# time is a backstop far above what the budget takes), so the fronts do not
# depend on the machine's load.
budget: {evaluations: 3000, seconds: 900, starts: 4}
seed: 1
threads: 0                                   # 0 = all cores; the fronts do not depend on it
