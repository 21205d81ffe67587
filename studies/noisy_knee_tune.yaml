# A small tune of the reset rule's regularisation alone (reset_dwell,
# reset_deadband; every other gain kept at the reset_family SMC+Clegg knee's)
# under 0.2 mm of position noise: IAE against TVu, 60 evaluations.
# (docs/reset_family.md, "Under measurement noise")
# Run: cleggtune tune studies/noisy_knee_tune.yaml      (results/noisy_knee_tune/, seconds)
name: noisy_knee_tune
scenario: noisy_knee.yaml
tuning:
  include: ../tuning/iae_tvu.yaml
  gains_by_controller:
    SMC+Clegg family knee: [reset_dwell, reset_deadband]
  budget: {evaluations: 60, seconds: 600, starts: 1}
tune: [SMC+Clegg family knee]
