# yaml-language-server: $schema=../schemas/case.schema.json
#
# A full trip of a high-rise traction elevator, lateral motion, with building sway at the top.
#
#   machine room  x = 0  ---- hoist.start joined to `top`, a support that moves laterally
#        |                    with the building (harmonic sway, smoothly ramped in)
#        |  hoist: string, x pointing down, l(t) = 250 m - height(t)
#        |  P(x, t) = (m_car + rho (l - x)) (g - dv/dt)
#        |
#      [car] x = l(t) ---- hoist.end joined to the car
#        |~~~ guide_upper, guide_lower: lateral springs car -> ground (guide shoes)
#        |~~~ guide_damping: lateral damper car -> ground
#
# The trip: the car travels 240 m DOWN, from the top landing (rope length 10 m below the
# traction sheave) to the lowest landing (rope length 250 m), so the hoist rope pays out and
# lengthens; x is measured from the sheave, which is fixed to the building. The law `height`
# is the car's height above the lowest landing in the jerk_limited law's own convention
# (negative distance = downwards); the rope length is 250 - height.
# The first rope mode falls from about 4.4 Hz at 10 m to 0.19 Hz at 250 m (the car on its
# guides stays near 0.8 Hz; see `sdsm modes --at`), approaching the building sway frequency
# (period 6 s, 0.167 Hz): the rope's lateral response grows as the car nears the bottom (to
# about 2.6 times the sway amplitude at mid-span here), the classic rope-sway problem of tall
# buildings. The car itself, held by guides far stiffer than the rope's lateral stiffness
# P/l, moves only a few mm.
#
# Timeline: the sway ramps in over one period from t = 0; the car departs at t = 4 s and
# arrives at t = 57.7 s (53.7 s trip: 5.7 s accelerating, 42.3 s at 5 m/s, 5.7 s
# decelerating); the run ends at 62 s, the car at rest at the bottom.
# Numerics: 12 internal sines (converged to about 1e-6 m against 24), DOP853; the shortest
# rope (10 m, at the start) sets the explicit step.
#
# Simplifications: the guide rails are taken as stationary (`ground`), only the machine room
# moves with the sway; the car is a point mass (the two guide shoes act in parallel, so only
# their sum matters here); the rope's bending stiffness is neglected (string).
#
# Values (typical, not from one specific source): a set of six 11 mm steel wire ropes of
# 0.4167 kg/m each, 2.5 kg/m in total (see the rope_set comment); car plus load 2000 kg; two roller guide shoe
# sets of 2.5e4 N/m each (5e4 N/m together); guide damping 2e3 N s/m (about 10 % of critical
# for the car on its guides); rated speed 5 m/s, acceleration 1 m/s^2, jerk 1.5 m/s^3; building
# sway period 6 s, amplitude 0.1 m at the machine room (moderate wind on a ~250 m tower).
schema_version: 1
name: travel_lateral
description: >-
  Full 240 m downward trip of a high-rise traction elevator car (jerk-limited profile, 5 m/s,
  1 m/s^2, 1.5 m/s^3): lateral vibration of the lengthening hoist rope (string, 10 m to 250 m)
  and the guided car, excited by building sway at the machine room (6 s period, 0.1 m amplitude,
  smoothly ramped in). Parameter values are typical high-rise traction elevator data, not from
  one specific source: six 11 mm steel wire ropes of 0.4167 kg/m each (a rope set, 2.5 kg/m
  in total), car plus load 2000 kg, guide shoe stiffness 2 x 2.5e4 N/m, guide damping 2e3 N s/m;
  of the same kind as the elevator cable-car examples of Zhu and Ren (2013), J. Vib. Acoust.
  135(5), Part II.
gravity: 9.81
laws:
  height:
    type: jerk_limited
    distance: -240.0
    initial: 240.0
    max_speed: 5.0
    max_acceleration: 1.0
    max_jerk: 1.5
    start_time: 4.0
  sway:
    type: harmonic
    amplitude: 0.1
    frequency: 0.16666666666666666
    start_time: 0.0
    ramp_time: 6.0
components:
  - type: support
    id: top
    description: Traction sheave in the machine room, moving with the building.
  - type: string
    id: hoist
    description: Hoist ropes (6 x 11 mm) as one rope set, x from the sheave downward.
    length: {offset: 250.0, terms: [{law: height, scale: -1.0}]}
    material_speed: length_rate
    rope_set:   # 6 x 11 mm steel wire ropes: 0.4167 kg/m each (41.7 kg/100 m, API Spec 9A /
                # ISO 2408 Table C.1, 11 mm); totals 2.5 kg/m
      {count: 6, diameter: 0.011, linear_density_per_rope: 0.4166666666666667}
    orientation: down
    tension: {type: gravity, end_mass: car}
    trials: 12
  - type: point_mass
    id: car
    description: Car plus load.
    mass: 2000.0
  - type: spring
    id: guide_upper
    stiffness: 2.5e4
    direction: lateral
    ends: [car, ground]
  - type: spring
    id: guide_lower
    stiffness: 2.5e4
    direction: lateral
    ends: [car, ground]
  - type: damper
    id: guide_damping
    damping: 2.0e3
    direction: lateral
    ends: [car, ground]
interfaces:
  - type: join
    id: sheave
    points: [top, hoist.start]
    directions: [lateral]
  - type: join
    id: hitch
    points: [hoist.end, car]
excitations:
  - type: motion
    support: top
    direction: lateral
    displacement: sway
initial:
  type: static
solver:
  start_time: 0.0
  end_time: 62.0
  output_step: 0.05
  method: DOP853
  rtol: 1.0e-8
  atol: 1.0e-10
output:
  grid_points: 51
modes:
  count: 6
