# yaml-language-server: $schema=../schemas/case.schema.json
#
# Lateral vibration of an elevator car modelled as a rigid body (lateral shift and rotation)
# on four roller guide shoes (lumped into one spring-damper pair at the top and one at the
# bottom of the car frame), hung from a tensioned-beam hoist rope, under building sway at the
# machine room and a guide-rail irregularity.
#
#   machine room  x = 0 ---- hoist.start joined laterally to `top` (building sway, harmonic)
#        |  hoist: beam (EI small), orientation down, l(t) = 10 m + travel(t),
#        |  P(x, t) = (m_car + rho (l - x)) (g - a)
#   car.hitch [0, -1.6] ---- hoist.end (1.6 m above the centre of mass)
#   car.top_shoe [0, -1.5] ---- shoe_top spring + damper ---- rail_top (rail irregularity)
#   car.bottom_shoe [0, 1.5] -- shoe_bottom spring + damper -- rail_bottom
#
# The rail irregularity: a harmonic rail profile of wavelength 5 m and amplitude 1 mm along the
# rail (`rail` excitations), seen by each shoe at its own position along the rail: the top
# shoe at s = travel(t), the bottom shoe 3 m further down (offset 3 m), so at the cruise speed
# 2.5 m/s both see 0.5 Hz, the bottom one with the phase lag 2 pi 3 / 5 rad, and during
# acceleration and stop the frequency follows the speed.
# Simplifications: the car is planar (one lateral direction); the rope's lateral slope at the
# hitch is free (pinned hitch; `slope_join` would clamp it); the sway
# (period 5 s, 50 mm, ramped in over 5 s) moves only the machine room; 8 internal terms.
# Short trip: 20 m down (2.5 m/s, 1 m/s^2, 1.5 m/s^3, about 10.5 s), run to 14 s.
# Outputs: car lateral displacement and rotation (bodies/car/lateral, bodies/car/rotation),
# rope displacement, bending moment, shear force; the guide-shoe (contact) forces are the
# spring forces k (u_shoe - u_rail).
#
# Values (typical, not from one specific source): hoist ropes 4 x 10 mm (a rope set: 1.6 kg/m,
# bending stiffness EI = 4 x 5 N m^2, a few per cent of the solid-section value); car plus load 1500 kg,
# rotational inertia 3000 kg m^2 about the centre of mass; shoe stiffness 6e4 N/m and damping
# 1.5e3 N s/m per level.
schema_version: 1
name: car_rigid_lateral
description: >-
  Lateral and rotational vibration of a rigid-body elevator car on top and bottom guide shoes
  (spring plus damper each), hung at a hitch above its centre of mass from a tensioned-beam
  hoist rope (EI = 20 N m^2), during a short 20 m downward trip, excited by building sway at
  the machine room (50 mm, 5 s) and a 1 mm guide-rail irregularity of 5 m wavelength along the
  rail, seen at each shoe's position. Parameter values are typical elevator data, not from
  one specific source: 1.6 kg/m rope, car 1500 kg and 3000 kg m^2, shoes 6e4 N/m and
  1.5e3 N s/m.
gravity: 9.81
laws:
  travel:
    type: jerk_limited
    distance: 20.0
    max_speed: 2.5
    max_acceleration: 1.0
    max_jerk: 1.5
    start_time: 1.0
  sway: {type: harmonic, amplitude: 0.05, frequency: 0.2, ramp_time: 5.0}
components:
  - {type: support, id: top, description: Machine room (building sway).}
  - type: beam
    id: hoist
    description: Hoist ropes (4 x 10 mm) as one tensioned beam, x from the sheave downward.
    length: {offset: 10.0, terms: [{law: travel}]}
    rope_set:   # 4 x 10 mm steel wire ropes, 0.40 kg/m each (a steel-core rope; a 6x7 fibre-core
                # one weighs 0.345 kg/m: 34.5 kg/100 m, API Spec 9A / ISO 2408 Table C.1)
                # EI 5 N m^2 each (a few per cent of the solid-section value)
                # totals 1.6 kg/m and EI = 20 N m^2
      {count: 4, diameter: 0.010, linear_density_per_rope: 0.4, bending_stiffness_per_rope: 5.0}
    tension: {type: gravity, end_mass: car}
    orientation: down
    trials: 8
  - type: rigid_body
    id: car
    description: Car plus load, rigid.
    mass: 1500.0
    inertia: 3000.0
    points: {hitch: [0.0, -1.6], top_shoe: [0.0, -1.5], bottom_shoe: [0.0, 1.5]}
  - {type: support, id: rail_top, description: Guide rail at the top shoe (irregularity).}
  - {type: support, id: rail_bottom, description: Guide rail at the bottom shoe (irregularity).}
  - {type: spring, id: shoe_top, stiffness: 6.0e4, direction: lateral, ends: [car.top_shoe, rail_top]}
  - {type: damper, id: shoe_top_damping, damping: 1.5e3, direction: lateral, ends: [car.top_shoe, rail_top]}
  - {type: spring, id: shoe_bottom, stiffness: 6.0e4, direction: lateral, ends: [car.bottom_shoe, rail_bottom]}
  - {type: damper, id: shoe_bottom_damping, damping: 1.5e3, direction: lateral, ends: [car.bottom_shoe, rail_bottom]}
interfaces:
  - {type: join, id: sheave, points: [top, hoist.start], directions: [lateral]}
  - {type: join, id: hitch, points: [hoist.end, car.hitch], directions: [lateral]}
excitations:
  - {type: motion, support: top, direction: lateral, displacement: sway}
  - {type: rail, support: rail_top, direction: lateral, position: travel, profile: {type: harmonic, amplitude: 0.001, wavelength: 5.0}}
  - {type: rail, support: rail_bottom, direction: lateral, position: travel, offset: 3.0, profile: {type: harmonic, amplitude: 0.001, wavelength: 5.0}}
initial:
  type: static
solver:
  start_time: 0.0
  end_time: 14.0
  output_step: 0.02
  method: DOP853
  rtol: 1.0e-7
  atol: 1.0e-9
output:
  grid_points: 41
modes:
  count: 6
