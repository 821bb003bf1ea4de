# yaml-language-server: $schema=../schemas/case.schema.json
#
# A short, coarse version of cases/hanging_rope_lateral.yaml for parameter studies that must
# run fast (the batch tests, the SLURM and Dask examples): a 60 m hanging hoist rope with the
# car on a lateral guide spring, plucked, 1 s of free vibration with 6 trial functions.
# Values are typical, not from one specific source (see hanging_rope_lateral.yaml).
schema_version: 1
name: hanging_short
description: >-
  Short hanging hoist rope (string, gravity tension) with the car on a lateral guide spring,
  plucked and left to vibrate for 1 s; a fast base case for parameter studies.
gravity: 9.81
components:
  - type: string
    id: hoist
    length: 60.0
    linear_density: 2.5
    orientation: down
    tension: {type: gravity, end_mass: car}
    trials: 6
  - type: point_mass
    id: car
    mass: 2000.0
  - type: spring
    id: guide
    stiffness: 5.0e4
    direction: lateral
    ends: [car, ground]
interfaces:
  - type: fixed
    id: sheave
    point: hoist.start
    directions: [lateral]
  - type: join
    id: hitch
    points: [hoist.end, car]
initial:
  type: coordinates
  internal:
    hoist: [0.05]
solver:
  end_time: 1.0
  output_step: 0.02
  method: DOP853
  rtol: 1.0e-8
  atol: 1.0e-10
output:
  grid_points: 11
modes:
  count: 3
