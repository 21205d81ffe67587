# my_robot_tune.yaml
name: my_robot_tune
scenario: ../../studies/paper.yaml              # the paper's path and disturbance, SMC and SMC+Clegg
plant: results/my_robot/identified.yaml         # your platform (and its input delay)
tuning:
  include: ../../tuning/iae_tvu.yaml            # IAE against TVu, max_error <= 0.2 m on every run
  robust:                                       # every candidate on 16 plants drawn from the fit
    samples: 16
    plant_uncertainty: {from: results/my_robot/identified.yaml, scale: 1.0}
    statistic: max                              # the worst plant (or mean, or cvar)
tune: [SMC, SMC+Clegg]
