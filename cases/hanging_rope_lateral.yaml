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
# The rope: five 12 mm steel wire hoist ropes in parallel (1:1 roping), lumped into one
# equivalent rope. A 12 mm eight-strand rope weighs about 0.5 kg/m, so rho = 5 x 0.5 =
# 2.5 kg/m (typical catalogue value, not from one specific source).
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
  five 12 mm steel wire ropes of about 0.5 kg/m each lumped into one rope of 2.5 kg/m, car plus
  load 2000 kg, guide shoe stiffness 5e4 N/m, rope length 250 m; of the same kind as the
  elevator cable-car examples of Zhu and Ren (2013), J. Vib. Acoust. 135(5), Part II.
gravity: 9.81
components:
  - type: string
    id: hoist
    description: Equivalent hoist rope (5 x 12 mm), x from the sheave downward.
    length: 250.0
    linear_density: 2.5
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
