# yaml-language-server: $schema=../schemas/case.schema.json
#
# A mine conveyance (rigid body: lateral shift and rotation) carried by a hoisting rope and
# guided by two stationary guiding ropes, lateral and rotational (torsional in the plane)
# vibration during a short hoisting trip.
#
#   headframe  x = 0 ---- hoist.start joined laterally to `head` (headsheave, small lateral
#        |                vibration: harmonic 5 mm at 1.2 Hz, ramped in)
#        |  hoist: string, l(t) = 10 m + travel(t), P = (m + rho (l - x)) (g - a)
#   conv.hitch [0, -2.0]
#   conv.top_shoe    [-0.9, -1.8] -- shoe A (spring + damper) -- guide A (split at the shoe)
#   conv.bottom_shoe [ 0.9,  1.8] -- shoe B (spring + damper) -- guide B (split at the shoe)
#
# Each guiding rope is stationary material (material_speed: zero) anchored at the headframe
# (x = 0 of its upper span) and at the bottom of the shaft (x = 0 of its lower span, measured
# up), 60 m apart, tensioned by a 1e5 N weight at the bottom, and split at its shoe into two
# string spans whose lengths change with the hoisting: the upper span offset + travel, the
# lower one H - travel (H = 60 m minus the upper offset); the two spans' ends are joined at the
# shoe. Tension from the rope's own weight: lower span P = W + rho g x (x up from the bottom),
# upper span P = W + rho g H - rho g x (x down from the top), continuous at the shoe.
# The contact forces between the conveyance and the guiding ropes are the shoe spring forces
# k (u_shoe - u_rope), from bodies/conv (lateral, rotation) and the ropes' end displacements.
#
# The trip: the conveyance descends 20 m (3 m/s, 1 m/s^2, 2 m/s^3, about 9.7 s), run to 12 s
# (a short trip to keep the test run fast; a real shaft is hundreds of metres deep and 10 m/s).
# Simplifications: planar (one lateral direction and the rotation in the lateral-axial plane);
# guide rope A guides the top shoe level and guide rope B the bottom one (in a real shaft each
# rope runs through shoes at both levels: that would need a third, constant-length span between
# the shoes whose ends slide along the rope); the shoes are linear springs with clearance and
# friction neglected; the guide ropes' tension is static (tensioning weight, no dynamics of the
# weight); rope bending stiffness neglected (strings); 8 internal terms per span.
#
# Values (typical, not from one specific source): conveyance 8000 kg, 2.0e4 kg m^2; hoisting
# rope 5 kg/m; guiding ropes 4 kg/m with 1e5 N tensioning weights; shoe stiffness 2e5 N/m and
# damping 2e3 N s/m.
schema_version: 1
name: mine_conveyance
description: >-
  Lateral and rotational vibration of a mine conveyance (rigid body, 8000 kg) on a hoisting
  rope, guided by two stationary guiding ropes (each split at its shoe into two length-variant
  string spans with stationary material), during a short 20 m descent at 3 m/s, excited by a
  small lateral vibration of the headsheave; the shoe spring forces are the contact forces.
  Parameter values are typical mine hoist data, not from one specific source: hoisting rope
  5 kg/m, guiding ropes 4 kg/m tensioned by 1e5 N, shoes 2e5 N/m.
gravity: 9.81
laws:
  travel:
    type: jerk_limited
    distance: 20.0
    max_speed: 3.0
    max_acceleration: 1.0
    max_jerk: 2.0
    start_time: 1.0
  head_motion: {type: harmonic, amplitude: 0.005, frequency: 1.2, ramp_time: 2.0}
components:
  - {type: support, id: head, description: Headsheave (lateral vibration).}
  - type: string
    id: hoist
    description: Hoisting rope, x from the headsheave downward.
    length: {offset: 10.0, terms: [{law: travel}]}
    linear_density: 5.0
    tension: {type: gravity, end_mass: conv}
    orientation: down
    trials: 8
  - type: rigid_body
    id: conv
    description: Conveyance (cage or skip), rigid.
    mass: 8000.0
    inertia: 2.0e4
    points: {hitch: [0.0, -2.0], top_shoe: [-0.9, -1.8], bottom_shoe: [0.9, 1.8]}
  - type: string
    id: guide_a_upper
    description: Guide rope A above its shoe, x from the headframe down (stationary material).
    length: {offset: 10.2, terms: [{law: travel}]}
    material_speed: zero
    linear_density: 4.0
    tension: {type: gravity_from_start, start_force: 102354.4}
    orientation: down
    trials: 8
  - type: string
    id: guide_a_lower
    description: Guide rope A below its shoe, x from the shaft bottom up (stationary material).
    length: {offset: 49.8, terms: [{law: travel, scale: -1.0}]}
    material_speed: zero
    linear_density: 4.0
    tension: {type: gravity_from_start, start_force: 1.0e5}
    orientation: up
    trials: 8
  - type: string
    id: guide_b_upper
    description: Guide rope B above its shoe, x from the headframe down (stationary material).
    length: {offset: 13.8, terms: [{law: travel}]}
    material_speed: zero
    linear_density: 4.0
    tension: {type: gravity_from_start, start_force: 102354.4}
    orientation: down
    trials: 8
  - type: string
    id: guide_b_lower
    description: Guide rope B below its shoe, x from the shaft bottom up (stationary material).
    length: {offset: 46.2, terms: [{law: travel, scale: -1.0}]}
    material_speed: zero
    linear_density: 4.0
    tension: {type: gravity_from_start, start_force: 1.0e5}
    orientation: up
    trials: 8
  - {type: spring, id: shoe_a, stiffness: 2.0e5, direction: lateral, ends: [conv.top_shoe, guide_a_upper.end]}
  - {type: damper, id: shoe_a_damping, damping: 2.0e3, direction: lateral, ends: [conv.top_shoe, guide_a_upper.end]}
  - {type: spring, id: shoe_b, stiffness: 2.0e5, direction: lateral, ends: [conv.bottom_shoe, guide_b_upper.end]}
  - {type: damper, id: shoe_b_damping, damping: 2.0e3, direction: lateral, ends: [conv.bottom_shoe, guide_b_upper.end]}
interfaces:
  - {type: join, id: headsheave, points: [head, hoist.start], directions: [lateral]}
  - {type: join, id: hitch, points: [hoist.end, conv.hitch], directions: [lateral]}
  - {type: fixed, id: anchor_a_top, point: guide_a_upper.start}
  - {type: fixed, id: anchor_a_bottom, point: guide_a_lower.start}
  - {type: fixed, id: anchor_b_top, point: guide_b_upper.start}
  - {type: fixed, id: anchor_b_bottom, point: guide_b_lower.start}
  - {type: join, id: split_a, points: [guide_a_upper.end, guide_a_lower.end]}
  - {type: join, id: split_b, points: [guide_b_upper.end, guide_b_lower.end]}
excitations:
  - {type: motion, support: head, direction: lateral, displacement: head_motion}
initial:
  type: static
solver:
  start_time: 0.0
  end_time: 12.0
  output_step: 0.02
  method: DOP853
  rtol: 1.0e-7
  atol: 1.0e-9
output:
  grid_points: 41
modes:
  count: 6
