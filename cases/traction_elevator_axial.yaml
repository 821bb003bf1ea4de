# yaml-language-server: $schema=../schemas/case.schema.json
#
# A complete traction elevator, axial: car and counterweight on either side of the traction
# sheave, hoist ropes on both sides, compensating ropes on both sides around a pit sheave
# loaded by a tension weight.
#
#        traction sheave (radius 0.32 m, phi prescribed: the machine holds the nominal speed)
#      left |                      | right         tangent points move +R phi / -R phi (down)
#   hoist_car: rod down          hoist_cw: rod down
#   8 m + travel                  32 m - travel
#         [car]                     [cw]
#   comp_car: rod UP             comp_cw: rod UP   (x measured up from the pit sheave)
#   36 m - travel                 4 m + travel
#      left |                      | right
#        pit sheave (free rotation, its axle moves axially with the 600 kg tension weight)
#
# The car travels 20 m down (a full short trip, 2 m/s, 0.8 m/s^2, 1.2 m/s^3, about 13 s) and
# stops; the counterweight rises 20 m. sdsm checks at build time that each sheave keeps its
# total rope length (hoist ropes 40 m, compensating ropes 40 m). Outputs: the rope tensions on
# both sides of the traction sheave (components/hoist_car/tension, components/hoist_cw/tension
# at xi = 0) and of the pit sheave, the car's and counterweight's axial vibration, the pit
# sheave's rotation and axle motion (bodies/pit/rotation, bodies/pit/axial), and the torque
# the traction machine applies over the trip (bodies/traction/rotation/drive_torque, N*m;
# 587.7 N m at rest: the counterweight side is heavier).
# The run starts from the static equilibrium at the top; the tension weight splits equally
# onto the two compensating ropes (the pit sheave turns freely).
#
# Results (the results: section at the end): the traction check at the traction sheave (single
# wrap, pi rad; undercut groove of EN 81-50, undercut 100 deg, seat 30 deg, mu = 0.1 for car
# loading; and the EN 81-50 car-stalled condition, counterweight on its buffers, with an
# assumed empty car of 1100 kg and mu = 0.2: the ropes must slip), the safety factor of the
# hoist ropes (4 x 60 kN minimum breaking load, 12 required), rainflow tables at mid-rope and
# the ISO 18738-1 ride measures of the car.
#
# Simplifications: no slip on either sheave (traction is checked, not modelled); the traction
# sheave's vibration rotation is prescribed zero (an ideal speed-controlled machine; replace the
# rotation excitation by a torque to let it respond); ropes leave the sheaves vertically
# (the sheave diameter and the car/counterweight offsets are ignored in the geometry);
# car and counterweight are point masses; 6 internal terms per rope (coarse); Radau with rtol
# 1e-6 and a coarse atol 1e-6 to keep the run short (see travel_axial.yaml on atol).
#
# Values (typical, not from one specific source): hoist ropes a set of 4 x 10 mm per side
# (1.6 kg/m, EA = 2.4e7 N, minimum breaking load 4 x 60 kN in total), compensating ropes a set
# of 4 x 10 mm (1.6 kg/m, EA = 2.0e7 N); see the rope_set comments; car plus load
# 1500 kg, counterweight 1700 kg (car plus about 40 % of a 500 kg load); traction sheave
# radius 0.32 m, inertia 50 kg m^2; pit sheave radius 0.3 m, inertia 8 kg m^2, 60 kg; tension
# weight 600 kg; distributed damping 10 N s/m^2.
schema_version: 1
name: traction_elevator_axial
description: >-
  Axial vibration of a traction elevator during a short full trip (car 20 m down at 2 m/s):
  car and counterweight on either side of a speed-controlled traction sheave, hoist ropes on
  both sides (8 m to 28 m and 32 m to 12 m), compensating ropes below both around a pit sheave
  with a 600 kg tension weight; rope tensions on both sides of each sheave. Parameter values
  are typical mid-rise elevator data, not from one specific source: 1.6 kg/m ropes, EA 2.4e7 N
  and 2.0e7 N, car plus load 1500 kg, counterweight 1700 kg.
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
  - type: sheave
    id: traction
    description: Traction sheave in the machine room.
    radius: 0.32
    inertia: 50.0
  - type: rod
    id: hoist_car
    description: Hoist ropes on the car side, x from the sheave downward.
    length: {offset: 8.0, terms: [{law: travel}]}
    rope_set:   # 4 x 10 mm steel wire ropes, 0.40 kg/m each (a steel-core rope; a 6x7 fibre-core
                # one weighs 0.345 kg/m: 34.5 kg/100 m, API Spec 9A / ISO 2408 Table C.1)
                # EA 6e6 N each (metallic area about 50 mm^2, rope modulus about 1.2e11 Pa)
                # MBL 60 kN each (58.8 kN for 10 mm grade 1770, API Spec 9A Table C.1)
                # totals 1.6 kg/m, EA = 2.4e7 N, MBL 2.4e5 N
      {count: 4, diameter: 0.010, linear_density_per_rope: 0.4, axial_stiffness_per_rope: 6.0e6,
       minimum_breaking_load_per_rope: 6.0e4}
    damping: 10.0
    orientation: down
    trials: 6
  - type: rod
    id: hoist_cw
    description: Hoist ropes on the counterweight side, x from the sheave downward.
    length: {offset: 32.0, terms: [{law: travel, scale: -1.0}]}
    rope_set:   # 4 x 10 mm steel wire ropes, 0.40 kg/m each (a steel-core rope; a 6x7 fibre-core
                # one weighs 0.345 kg/m: 34.5 kg/100 m, API Spec 9A / ISO 2408 Table C.1)
                # EA 6e6 N each (metallic area about 50 mm^2, rope modulus about 1.2e11 Pa)
                # MBL 60 kN each (58.8 kN for 10 mm grade 1770, API Spec 9A Table C.1)
                # totals 1.6 kg/m, EA = 2.4e7 N, MBL 2.4e5 N
      {count: 4, diameter: 0.010, linear_density_per_rope: 0.4, axial_stiffness_per_rope: 6.0e6,
       minimum_breaking_load_per_rope: 6.0e4}
    damping: 10.0
    orientation: down
    trials: 6
  - {type: point_mass, id: car, description: Car plus load., mass: 1500.0}
  - {type: point_mass, id: cw, description: Counterweight., mass: 1700.0}
  - type: rod
    id: comp_car
    description: Compensating rope below the car, x from the pit sheave upward.
    length: {offset: 36.0, terms: [{law: travel, scale: -1.0}]}
    rope_set:   # 4 x 10 mm steel wire ropes, 0.40 kg/m each (a steel-core rope; a 6x7 fibre-core
                # one weighs 0.345 kg/m: 34.5 kg/100 m, API Spec 9A / ISO 2408 Table C.1)
                # EA 5e6 N each (a compensating rope, less stiff)
                # totals 1.6 kg/m and EA = 2.0e7 N
      {count: 4, diameter: 0.010, linear_density_per_rope: 0.4, axial_stiffness_per_rope: 5.0e6}
    damping: 10.0
    orientation: up
    trials: 6
  - type: rod
    id: comp_cw
    description: Compensating rope below the counterweight, x from the pit sheave upward.
    length: {offset: 4.0, terms: [{law: travel}]}
    rope_set:   # 4 x 10 mm steel wire ropes, 0.40 kg/m each (a steel-core rope; a 6x7 fibre-core
                # one weighs 0.345 kg/m: 34.5 kg/100 m, API Spec 9A / ISO 2408 Table C.1)
                # EA 5e6 N each (a compensating rope, less stiff)
                # totals 1.6 kg/m and EA = 2.0e7 N
      {count: 4, diameter: 0.010, linear_density_per_rope: 0.4, axial_stiffness_per_rope: 5.0e6}
    damping: 10.0
    orientation: up
    trials: 6
  - type: sheave
    id: pit
    description: Compensating (tension) sheave in the pit, axle free to move vertically.
    radius: 0.3
    inertia: 8.0
    mass: 60.0
  - {type: point_mass, id: tension_weight, description: Tension weight on the pit sheave axle., mass: 600.0}
interfaces:
  - {type: join, points: [traction.left, hoist_car.start]}
  - {type: join, points: [traction.right, hoist_cw.start]}
  - {type: join, points: [hoist_car.end, car]}
  - {type: join, points: [hoist_cw.end, cw]}
  - {type: join, points: [comp_car.end, car]}
  - {type: join, points: [comp_cw.end, cw]}
  - {type: join, points: [pit.left, comp_car.start]}
  - {type: join, points: [pit.right, comp_cw.start]}
  - {type: join, points: [pit, tension_weight]}
excitations:
  - {type: rotation, sheave: traction, angle: 0.0}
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
results:
  traction:
    - {sheave: traction, wrap_angle: 3.14159, groove: {type: undercut, angle: 1.745, seat_angle: 0.524},
       stalled: {counterweight: cw, masses: {car: 1100.0}}}
  safety:
    hoist_car: {required_factor: 12}   # breaking load: the rope set's, 4 x 60 kN
    hoist_cw: {required_factor: 12}
  fatigue: {positions: [0.5]}
  ride: {car: car}
