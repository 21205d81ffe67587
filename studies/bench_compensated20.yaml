# The second scenario of the front-quality benchmark (tests/bench/front_quality_bench.cc,
# docs/tuning.md): as studies/bench_clegg20.yaml (20 s, disturbance at [15, 15.5) s,
# SMC+Clegg over the default box, IAE against TVu, max_error <= 0.3 m) on the
# `compensated` platform (an inner velocity loop, gain 20 1/s), where the paper's
# gains track well and the front has a different shape.
# Run: cleggtune tune studies/bench_compensated20.yaml
name: bench_compensated20
scenario: paper.yaml
plant: {platform: compensated}
simulation: {duration: 20}
tuning: {include: ../tuning/iae_tvu.yaml, constraints: [{metric: max_error, max: 0.3}],
         budget: {evaluations: 300}}
tune: [SMC+Clegg]
