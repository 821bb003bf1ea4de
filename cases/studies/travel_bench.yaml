# yaml-language-server: $schema=../../schemas/study.schema.json
#
# The benchmark study: 200 variants (car mass x guide stiffness, 20 x 10) of the travel case,
# cut to the first 10 s of the trip. Run with `python -m sdsm.batch.bench`.
description: 200 variants of cases/travel_lateral.yaml (10 s of the trip) for the benchmark.
base: ../travel_lateral.yaml
combine: grid
parameters:
  - path: solver.end_time
    values: [10.0]
  - path: components.car.mass
    values: {linspace: [1500.0, 2500.0, 20]}
  - path: components.guide_upper.stiffness
    values: {logspace: [1.0e4, 5.0e4, 10]}
metrics:
  - name: car_max
    quantity: bodies.car.lateral.displacement
    reduce: max_abs
  - name: tension_top_max
    quantity: components.hoist.tension
    at: 0.0
    reduce: max
