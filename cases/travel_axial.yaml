# yaml-language-server: $schema=../schemas/case.schema.json
#
# The same 240 m downward trip as travel_lateral.yaml, axial motion: rope tension and car
# acceleration while starting, cruising and stopping.
#
#   machine room  x = 0  ---- hoist.start fixed axially (traction sheave; the rope is paid out
#        |                    through it at the speed v = dl/dt)
#        |  hoist: rod, x pointing down, l(t) = 250 m - height(t), EA, own weight
#        |
#      [car] x = l(t) ---- hoist.end joined to the car
#
# Axial coordinates are vibrations about the nominal (rigid) motion: the rod displacement u
# includes the static stretch, the car's axial coordinate is measured downward from its
# nominal position, which follows the rope end, l(t). The car's total acceleration (downward)
# is nominal_acceleration + acceleration; the rope tension is EA u_x.
# The run starts from the static equilibrium with the car at rest at the top landing.
# The axial frequency of the car on the rope falls from about 7 Hz at 10 m to 1.35 Hz at 250 m.
#
# The trip: from the top landing (rope length 10 m) to the lowest landing (250 m), law
# `height` = car height above the lowest landing (jerk_limited, negative distance = down).
# Timeline: the car departs at t = 4 s and arrives at t = 57.7 s (5.7 s accelerating, 42.3 s
# at 5 m/s, 5.7 s decelerating); the run ends at 64 s, the car at rest at the bottom.
#
# Numerics: axial rods are stiff (the rope's own axial modes reach about 3 kHz at 10 m with 10
# trials): implicit Radau with the analytic Jacobian, rtol 1e-6. Every switch of the jerk
# excites those modes a little (velocity amplitudes of order 1e-8 m/s), and the error control
# follows them wherever they exceed atol: atol 1e-9 costs about 100 s on this run, atol 1e-7
# about 9 s and agrees with the 1e-9 run to 0.05 N in tension and 3e-5 m/s^2 in car
# acceleration; atol 1e-6 is too loose (errors of 100 N around the departure).
#
# Values (typical, not from one specific source): a set of six 11 mm steel wire ropes,
# 2.5 kg/m and EA = 6 x 6.667e6 N = 4e7 N in total (see the rope_set comment); a small distributed damping of 10 N s/m^2
# (about 2 % of critical for the car bounce at 250 m, less on the short rope); car plus load
# 2000 kg; rated speed 5 m/s, acceleration 1 m/s^2, jerk 1.5 m/s^3.
schema_version: 1
name: travel_axial
description: >-
  Full 240 m downward trip of a high-rise traction elevator car (jerk-limited profile, 5 m/s,
  1 m/s^2, 1.5 m/s^3): axial vibration of the lengthening hoist rope (rod with static stretch,
  10 m to 250 m) and the car; rope tension and car acceleration during start, cruise and stop.
  Parameter values are typical high-rise traction elevator data, not from one specific source:
  six 11 mm steel wire ropes (a rope set, 2.5 kg/m and EA = 4e7 N in total), car plus load
  2000 kg; of the same kind as the elevator cable-car examples of Zhu and Ren (2013), J. Vib.
  Acoust. 135(5), Part II.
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
components:
  - type: rod
    id: hoist
    description: Hoist ropes (6 x 11 mm) as one rope set, x from the sheave downward.
    length: {offset: 250.0, terms: [{law: height, scale: -1.0}]}
    material_speed: length_rate
    rope_set:   # 6 x 11 mm steel wire ropes: 0.4167 kg/m each (41.7 kg/100 m, API Spec 9A /
                # ISO 2408 Table C.1, 11 mm); EA 6.667e6 N each (metallic area about 67 mm^2,
                # rope modulus about 1e11 Pa); totals 2.5 kg/m and 4e7 N
      {count: 6, diameter: 0.011, linear_density_per_rope: 0.4166666666666667,
       axial_stiffness_per_rope: 6666666.666666667}
    damping: 10.0
    orientation: down
    trials: 10
  - type: point_mass
    id: car
    description: Car plus load.
    mass: 2000.0
interfaces:
  - type: fixed
    id: sheave
    point: hoist.start
    directions: [axial]
  - type: join
    id: hitch
    points: [hoist.end, car]
initial:
  type: static
solver:
  start_time: 0.0
  end_time: 64.0
  output_step: 0.02
  method: Radau
  rtol: 1.0e-6
  atol: 1.0e-7
modes:
  count: 6
