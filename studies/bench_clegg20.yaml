# The held-out scenario of the front-quality benchmark (tests/bench/front_quality_bench.cc,
# docs/tuning.md): the paper's plant and inclined square cut to its first 20 s,
# with the paper's disturbance at [15, 15.5) s inside it, SMC+Clegg over the
# default gain box, IAE against TVu subject to max_error <= 0.3 m.
# Run: cleggtune tune studies/bench_clegg20.yaml
name: bench_clegg20
scenario: paper.yaml        # plant, erk integrator, reference, disturbance, controllers
simulation: {duration: 20}
tuning: {include: ../tuning/iae_tvu.yaml, constraints: [{metric: max_error, max: 0.3}],
         budget: {evaluations: 300}}
tune: [SMC+Clegg]
