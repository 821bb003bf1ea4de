# yaml-language-server: $schema=../schemas/case.schema.json
#
# A car with a hoist rope above and a compensating rope below, both length-variant, axial.
#
#   drum / sheave  x = 0 ---- hoist.start fixed axially (the rope is paid out through it)
#        |  hoist: rod, orientation down, l(t) = 10 m + travel(t)
#      [car] ---- hoist.end and comp.end joined to the car
#        |  comp: rod, orientation UP (x measured up from the pit), l(t) = 40 m - travel(t)
#   pit  x = 0 ---- comp.start joined to the tension weight (a point mass hanging in the
#                   compensating rope's loop at the pit sheave, free to move axially)
#
# The car travels 20 m down (short trip, 2 m/s, 0.8 m/s^2, 1.2 m/s^3, about 13 s), so the
# hoist rope lengthens from 10 m to 30 m and the compensating rope shortens from 40 m to 20 m.
# The run starts from the static equilibrium at the top: hoist tension at the drum
# (m_car + m_weight + rho_h l_h + rho_c l_c) g, compensating rope tension m_weight g at the pit,
# m_weight g + rho_c g l_c at the car.
#
# Simplifications: the pit sheave's rotation and the other side of the compensating loop are
# left out (the tension weight acts directly on the rope's pit end, as a one-sided tension
# weight); the hoist rope's top end is fixed (an ideal speed-controlled drive); the car is a
# point mass; 6 internal terms per rope (coarse, enough for the car bounce and the first rope
# modes); rtol 1e-6 and a coarse atol 1e-6 to keep the run short (about 5 s; travel_axial.yaml shows that atol 1e-6 can leave errors of order 100 N in tension right after the jerk switches: use 1e-7 for design numbers).
#
# Values (typical, not from one specific source): hoist ropes and compensating ropes each a
# set of 4 x 10 mm (1.6 kg/m; EA = 2.4e7 N and 2.0e7 N in total, see the rope_set
# comments); car plus load 1500 kg; tension weight 400 kg; small distributed damping
# 10 N s/m^2.
schema_version: 1
name: car_compensated_axial
description: >-
  Axial vibration of an elevator car on a lengthening hoist rope (10 m to 30 m) with a
  shortening compensating rope below it (40 m to 20 m, measured up from the pit, loaded by a
  400 kg tension weight) during a short 20 m downward trip (2 m/s). Parameter values are
  typical mid-rise elevator data, not from one specific source: 1.6 kg/m ropes, EA 2.4e7 N and
  2.0e7 N, car plus load 1500 kg.
gravity: 9.81
laws:
  travel:
    type: jerk_limited
    distance: 20.0
    max_speed: 2.0
    max_acceleration: 0.8
    max_jerk: 1.2
    start_time: 1.0
components:
  - type: rod
    id: hoist
    description: Hoist ropes (4 x 10 mm) as one rope set, x from the drive downward.
    length: {offset: 10.0, terms: [{law: travel}]}
    rope_set:   # 4 x 10 mm steel wire ropes, 0.40 kg/m each (a steel-core rope; a 6x7 fibre-core
                # one weighs 0.345 kg/m: 34.5 kg/100 m, API Spec 9A / ISO 2408 Table C.1)
                # EA 6e6 N each (metallic area about 50 mm^2, rope modulus about 1.2e11 Pa)
                # totals 1.6 kg/m and EA = 2.4e7 N
      {count: 4, diameter: 0.010, linear_density_per_rope: 0.4, axial_stiffness_per_rope: 6.0e6}
    damping: 10.0
    orientation: down
    trials: 6
  - type: point_mass
    id: car
    description: Car plus load.
    mass: 1500.0
  - type: rod
    id: comp
    description: Compensating ropes (4 x 10 mm) as one rope set, x from the pit sheave upward.
    length: {offset: 40.0, terms: [{law: travel, scale: -1.0}]}
    rope_set:   # 4 x 10 mm steel wire ropes, 0.40 kg/m each (a steel-core rope; a 6x7 fibre-core
                # one weighs 0.345 kg/m: 34.5 kg/100 m, API Spec 9A / ISO 2408 Table C.1)
                # EA 5e6 N each (a compensating rope, less stiff)
                # totals 1.6 kg/m and EA = 2.0e7 N
      {count: 4, diameter: 0.010, linear_density_per_rope: 0.4, axial_stiffness_per_rope: 5.0e6}
    damping: 10.0
    orientation: up
    trials: 6
  - type: point_mass
    id: tension_weight
    description: Tension weight at the pit sheave (one-sided).
    mass: 400.0
interfaces:
  - {type: fixed, id: drive, point: hoist.start, directions: [axial]}
  - {type: join, id: hitch, points: [hoist.end, car]}
  - {type: join, id: comp_hitch, points: [comp.end, car]}
  - {type: join, id: pit, points: [comp.start, tension_weight]}
initial:
  type: static
solver:
  start_time: 0.0
  end_time: 14.0
  output_step: 0.02
  method: Radau
  rtol: 1.0e-6
  atol: 1.0e-6
modes:
  count: 6
