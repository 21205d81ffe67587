# Pareto fronts of IAE against TVu for SMC and SMC+Clegg on the paper's
# scenario. The configured (paper) gains are one starting point.
# Run: cleggtune tune studies/pareto_paper.yaml --overwrite   (replaces the committed results/pareto_paper/)
name: pareto_paper
scenario: paper.yaml        # plant, simulation (erk), reference, disturbances, noise, controllers
simulation: {duration: 40}  # keys given here override the scenario's, key by key
tuning: ../tuning/iae_tvu.yaml
tune: [SMC, SMC+Clegg]      # controller names from the scenario
