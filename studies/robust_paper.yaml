# Robust Pareto fronts of IAE against TVu for SMC and SMC+Clegg on the
# paper's scenario (docs/robust_tuning.md): every candidate runs on 16
# plant samples of B drawn from the shipped identification
# (results/identify_platform/identified.yaml: its B and full covariance), and
# each metric is the worst of the 16 (statistic: max), so a front point keeps
# max_error <= 0.2 m on every sample.
#
# The identified standard deviations come from one clean log of one
# platform (0.04 to 0.13 % of B1, B2, B4, B6): far narrower than the spread
# between robots, payloads and floors. scale: 100 widens every standard
# deviation 100 times (about 13 % on B1, 4 % on B2 and B4, 7 % on B6; the
# correlations of the fit kept), the uncertainty this example tunes for.
#
# Run: cleggtune tune studies/robust_paper.yaml --overwrite   (replaces the committed results/robust_paper/)
name: robust_paper
scenario: paper.yaml
tuning:
  include: ../tuning/iae_tvu.yaml
  budget: {evaluations: 800, seconds: 3600, starts: 4}   # per controller; the time budget is a backstop
  robust:
    samples: 16
    seed: 1
    plant_uncertainty:
      from: ../results/identify_platform/identified.yaml
      scale: 100
    statistic: max
tune: [SMC, SMC+Clegg]
