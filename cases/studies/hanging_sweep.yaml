# yaml-language-server: $schema=../../schemas/study.schema.json
#
# Four variants of the short hanging rope: car mass x rope density (2 x 2 grid).
#   sdsm sweep cases/studies/hanging_sweep.yaml --workers 2 -o outputs/hanging_sweep
#   sdsm batch plan cases/studies/hanging_sweep.yaml -o runs/hanging && sdsm batch slurm runs/hanging
description: Car mass and rope density of the short hanging rope; lateral response and f1.
base: ../hanging_short.yaml
combine: grid
parameters:
  - path: components.car.mass
    values: [1500.0, 2500.0]
  - path: components.hoist.linear_density
    values: {linspace: [2.0, 3.0, 2]}
metrics:
  - name: car_max
    quantity: bodies.car.lateral.displacement
    reduce: max_abs
  - name: car_rms
    quantity: bodies.car.lateral.displacement
    reduce: rms
  - name: mid_disp_end
    quantity: components.hoist.displacement
    at: 0.5
    reduce: value_at
    time: 1.0
  - name: tension_max
    quantity: components.hoist.tension
    reduce: max
  - name: tension_min
    quantity: components.hoist.tension
    reduce: min
  - name: f1
    quantity: first_frequency
