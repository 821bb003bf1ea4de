# yaml-language-server: $schema=../schemas/case.schema.json
#
# The mine conveyance of `mine_conveyance.yaml` with guide ropes of different tensions, joined
# rigidly to the conveyance (no shoe springs): guide rope A is tensioned by a 1e5 N weight,
# guide rope B by 1.2e5 N (20 % more). Everything else (hoisting rope, conveyance, trip,
# headsheave excitation, geometry) is as there; see that file for the layout and the
# simplifications.
#
#   conv.top_shoe    [-0.9, -1.8] == guide A (split at the guide point, rigid lateral join)
#   conv.bottom_shoe [ 0.9,  1.8] == guide B (split at the guide point, rigid lateral join)
#
# Each guide rope is written as in the shoe case: its two spans' ends joined to each other and
# the upper span's end joined to the conveyance point. The guide ropes are stationary material
# sliding through the guide points, so their tensions pull the conveyance neither up nor down
# and give its rotation no pendulum stiffness (only the hoisting rope, hung at the hitch, does);
# joining both span ends to the conveyance point instead gives the same model. The two guide
# tensions differ, so a false pendulum term (tension times the guide point's axial offset) would
# not cancel between the ropes: this case keeps that checked (tests/test_guided_conveyance.py).
# Guide rope tension: lower span P = W + rho g x (x up from the bottom), upper span
# P = W + rho g H - rho g x with W + rho g H = W + 4 * 9.81 * 60 = W + 2354.4 N.
schema_version: 1
name: mine_conveyance_tension_difference
description: >-
  Lateral and rotational vibration of a mine conveyance (rigid body, 8000 kg) on a hoisting
  rope, joined rigidly to two stationary guiding ropes of different tensions (1e5 N and
  1.2e5 N tensioning weights), each split at its guide point into two length-variant string
  spans, during a short 20 m descent at 3 m/s, excited by a small lateral vibration of the
  headsheave. Parameter values are typical mine hoist data, not from one specific source:
  hoisting rope 5 kg/m, guiding ropes 4 kg/m.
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
    description: Guide rope A above its guide point, x from the headframe down (stationary material).
    length: {offset: 10.2, terms: [{law: travel}]}
    material_speed: zero
    linear_density: 4.0
    tension: {type: gravity_from_start, start_force: 102354.4}
    orientation: down
    trials: 8
  - type: string
    id: guide_a_lower
    description: Guide rope A below its guide point, x from the shaft bottom up (stationary material).
    length: {offset: 49.8, terms: [{law: travel, scale: -1.0}]}
    material_speed: zero
    linear_density: 4.0
    tension: {type: gravity_from_start, start_force: 1.0e5}
    orientation: up
    trials: 8
  - type: string
    id: guide_b_upper
    description: Guide rope B above its guide point, x from the headframe down (stationary material).
    length: {offset: 13.8, terms: [{law: travel}]}
    material_speed: zero
    linear_density: 4.0
    tension: {type: gravity_from_start, start_force: 122354.4}
    orientation: down
    trials: 8
  - type: string
    id: guide_b_lower
    description: Guide rope B below its guide point, x from the shaft bottom up (stationary material).
    length: {offset: 46.2, terms: [{law: travel, scale: -1.0}]}
    material_speed: zero
    linear_density: 4.0
    tension: {type: gravity_from_start, start_force: 1.2e5}
    orientation: up
    trials: 8
interfaces:
  - {type: join, id: headsheave, points: [head, hoist.start], directions: [lateral]}
  - {type: join, id: hitch, points: [hoist.end, conv.hitch], directions: [lateral]}
  - {type: fixed, id: anchor_a_top, point: guide_a_upper.start}
  - {type: fixed, id: anchor_a_bottom, point: guide_a_lower.start}
  - {type: fixed, id: anchor_b_top, point: guide_b_upper.start}
  - {type: fixed, id: anchor_b_bottom, point: guide_b_lower.start}
  - {type: join, id: split_a, points: [guide_a_upper.end, guide_a_lower.end]}
  - {type: join, id: split_b, points: [guide_b_upper.end, guide_b_lower.end]}
  - {type: join, id: guide_a, points: [guide_a_upper.end, conv.top_shoe], directions: [lateral]}
  - {type: join, id: guide_b, points: [guide_b_upper.end, conv.bottom_shoe], directions: [lateral]}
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
