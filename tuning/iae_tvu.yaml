# Tuning recipe: the trade-off between tracking (IAE) and control
# effort (TVu) over the sliding-mode gains. A study (studies/*.yaml) names the
# scenario and the controllers; this file says what is searched and how.
name: iae_tvu
gains:                                       # searched gains; others keep the controller's value
  lambda1: {min: 1, max: 40, scale: log}     # sliding-surface slope (1/s), eq. 13
  kD:      {min: 0.1, max: 20, scale: log}   # switching gain (m/s), eq. 22
  delta:   {min: 0.05, max: 2, scale: log}   # boundary layer (m), eq. 22
  K_Cl:    {min: 0, max: 1, scale: linear}   # reset proportion, only for smc_clegg controllers
objectives: [IAE, TVu]                       # any two run metrics, both minimised
constraints: [{metric: max_error, max: 0.2}] # checked by cleggtune on every run; diverged runs are infeasible
                                             # (also the default of a recipe without `constraints:`; [] for none)
front: {search: surrogate, method: epsilon_constraint, points: 15}   # search: surrogate (docs/tuning.md) | classic;
                                                                      # method, points: classic only (or tchebycheff)
budget: {evaluations: 3000, seconds: 120, starts: 4}   # per controller; the time budget is a backstop
seed: 1                                      # the Sobol design's digital shift
threads: 0                                   # 0 = all cores; the front does not depend on it
