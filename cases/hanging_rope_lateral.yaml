# yaml-language-server: $schema=../schemas/case.schema.json
#
# A stationary hanging hoist rope with the car at its lower end, lateral motion only.
#
#   machine room   x = 0  ---- hoist.start, fixed laterally (traction sheave)
#        |
#        |  hoist: string, x pointing down, tension from gravity
#        |  P(x) = (m_car + rho (l - x)) g
#        |
#      [car] x = l ---- hoist.end joined to the car (point mass)
#        |~~~ guide: lateral spring car -> ground (guide shoes on stationary rails)
#
# This is exact reference 7.2 of the README's section The method (sdsm.reference.hanging_rope_frequencies): a fixed
# top, the car mass at the bottom and a lateral guide spring. `sdsm modes` on this case gives
# the lateral natural frequencies of the frozen system; the time run starts from a small
# pluck of the first sine term (5 cm at mid-span) and is a free, undamped vibration.
#
# The rope: a set of six 11 mm steel wire hoist ropes in parallel (1:1 roping), modelled as
# one rope with the set's totals. An 11 mm six- or eight-strand fibre-core rope weighs about
# 0.417 kg/m (41.7 kg/100 m, API Spec 9A / ISO 2408 Table C.1), so rho = 6 x 0.4167 = 2.5 kg/m.
# The car: empty car plus a part load, 2000 kg in total (typical value).
# The guide: roller guide shoes, an effective lateral stiffness of 5e4 N/m (typical range
# 1e4 - 1e5 N/m).
# The length: 250 m, a high-rise shaft with the car at the lowest landing.
schema_version: 1
name: hanging_rope_lateral
description: >-
  Stationary hanging hoist rope (string, gravity tension from the car weight and the rope's
  own weight) with the car at its lower end restrained laterally by a guide spring; fixed top.
  For lateral modal analysis against the exact Bessel-function solution (README, The method §7.2).
  Parameter values are typical high-rise traction elevator data, not from one specific source:
  six 11 mm steel wire ropes of 0.4167 kg/m each (a rope set, 2.5 kg/m in total), car plus
  load 2000 kg, guide shoe stiffness 5e4 N/m, rope length 250 m; of the same kind as the
  elevator cable-car examples of Zhu and Ren (2013), J. Vib. Acoust. 135(5), Part II.
gravity: 9.81
components:
  - type: string
    id: hoist
    description: Hoist ropes (6 x 11 mm) as one rope set, x from the sheave downward.
    length: 250.0
    rope_set:   # 6 x 11 mm steel wire ropes: 0.4167 kg/m each (41.7 kg/100 m, API Spec 9A /
                # ISO 2408 Table C.1, 11 mm); totals 2.5 kg/m
      {count: 6, diameter: 0.011, linear_density_per_rope: 0.4166666666666667}
    orientation: down
    tension: {type: gravity, end_mass: car}
    trials: 20
  - type: point_mass
    id: car
    description: Car plus load.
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
  end_time: 10.0
  output_step: 0.02
  method: DOP853
  rtol: 1.0e-8
  atol: 1.0e-10
modes:
  count: 6
