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
# The rope: five 12 mm steel wire hoist ropes in parallel (1:1 roping): rho = 5 x 0.5 kg/m and
# EA = 5 x 8e6 N (metallic area about 80 mm^2 per rope, rope modulus about 1e11 Pa: typical
# catalogue values, not from one specific source). The car: 2000 kg with its load.
# The length: 250 m. The first axial frequency is then about 1.35 Hz, the "bounce" of a car
# at the bottom of a high-rise shaft.
schema_version: 1
name: rope_car_axial
description: >-
  Hoist rope as a fixed-top rod (static stretch included) with the car hanging at its lower end;
  axial modes and the static stretch and tension against the exact solutions (README, The method §7.1; 5).
  Parameter values are typical high-rise traction elevator data, not from one specific source:
  five 12 mm steel wire ropes lumped into one rope with linear density 2.5 kg/m and axial
  stiffness EA = 4e7 N (5 x 8e6 N), car plus load 2000 kg, rope length 250 m; of the same kind
  as the elevator cable-car examples of Zhu and Ren (2013), J. Vib. Acoust. 135(5), Part II.
gravity: 9.81
components:
  - type: rod
    id: hoist
    description: Equivalent hoist rope (5 x 12 mm), x from the sheave downward.
    length: 250.0
    linear_density: 2.5
    axial_stiffness: 4.0e7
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
  method: Radau
  rtol: 1.0e-6
  atol: 1.0e-9
modes:
  count: 6
