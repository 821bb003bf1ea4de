# yaml-language-server: $schema=../schemas/case.schema.json
#
# The hoist rope as an elastic rod with the car at its lower end, axial motion only.
#
#   machine room   x = 0  ---- hoist.start, fixed axially (the sheave held still)
#        |
#        |  hoist: rod, x pointing down, EA, own weight rho g
#        |
#      [car] x = l ---- hoist.end joined to the car (point mass)
#
# The car hangs at rest: `initial: static` puts rope and car at the static equilibrium, where
# the axial displacement (static stretch, positive downward) is
#     u(x) = g (m x + rho (l x - x^2 / 2)) / EA
# and the tension EA u_x = (m + rho (l - x)) g (README, The method §5; sdsm.reference.hanging_rod_static).
# The run stays at that equilibrium; `sdsm modes` gives the axial frequencies, the roots of
# (b l) tan(b l) = rho l / m (README, The method §7.1; sdsm.reference.rod_end_mass_frequencies).
#
# The rope: a set of six 11 mm steel wire hoist ropes in parallel (1:1 roping): rho =
# 6 x 0.4167 kg/m (41.7 kg/100 m at 11 mm, API Spec 9A / ISO 2408 Table C.1) and EA =
# 6 x 6.667e6 N (metallic area about 67 mm^2 per rope, rope modulus about 1e11 Pa: typical
# values, not from one specific source). The car: 2000 kg with its load.
# The length: 250 m. The first axial frequency is then about 1.35 Hz, the "bounce" of a car
# at the bottom of a high-rise shaft.
schema_version: 1
name: rope_car_axial
description: >-
  Hoist rope as a fixed-top rod (static stretch included) with the car hanging at its lower end;
  axial modes and the static stretch and tension against the exact solutions (README, The method §7.1; 5).
  Parameter values are typical high-rise traction elevator data, not from one specific source:
  six 11 mm steel wire ropes (a rope set) with linear density 2.5 kg/m and axial stiffness
  EA = 4e7 N in total (6 x 0.4167 kg/m, 6 x 6.667e6 N), car plus load 2000 kg, rope length
  250 m; of the same kind
  as the elevator cable-car examples of Zhu and Ren (2013), J. Vib. Acoust. 135(5), Part II.
gravity: 9.81
components:
  - type: rod
    id: hoist
    description: Hoist ropes (6 x 11 mm) as one rope set, x from the sheave downward.
    length: 250.0
    rope_set:   # 6 x 11 mm steel wire ropes: 0.4167 kg/m each (41.7 kg/100 m, API Spec 9A /
                # ISO 2408 Table C.1, 11 mm); EA 6.667e6 N each (metallic area about 67 mm^2,
                # rope modulus about 1e11 Pa); totals 2.5 kg/m and 4e7 N
      {count: 6, diameter: 0.011, linear_density_per_rope: 0.4166666666666667,
       axial_stiffness_per_rope: 6666666.666666667}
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
  end_time: 2.0
  output_step: 0.02
  method: GA
  rtol: 1.0e-6
  atol: 1.0e-9
modes:
  count: 6
