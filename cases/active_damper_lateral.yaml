# yaml-language-server: $schema=../schemas/case.schema.json
#
# An active guide-shoe damper: the rigid-body car of car_rigid_lateral.yaml (lateral shift and
# rotation on top and bottom roller guide shoes, hung from a tensioned-beam hoist rope, during
# a 20 m trip, excited by building sway and a guide-rail irregularity) with one force actuator
# at each shoe, acting laterally between the car and the rail:
#
#   car.top_shoe [0, -1.5] ---- shoe_top spring + damper + actuator top_damper ---- rail_top
#   car.bottom_shoe [0, 1.5] -- shoe_bottom spring + damper + actuator bottom_damper -- rail_bottom
#
# The actuator forces [N] come from the user's controller through the step-by-step API, e.g.
# a velocity-feedback ("skyhook") damper F = -c v_shoe fed by each shoe's lateral car
# velocity (README "A controller in the loop"):
#
#   sim = sdsm.Simulation(sdsm.build(sdsm.load_case("cases/active_damper_lateral.yaml")))
#   sim.run(lambda s: {"top_damper": -3e3 * s["car.top_shoe.velocity.lateral"],
#                      "bottom_damper": -3e3 * s["car.bottom_shoe.velocity.lateral"]}, dt=0.01)
#
# `sdsm run` on this file (no controller) runs it with both actuator forces zero: the passive
# car of car_rigid_lateral.yaml. The rail irregularity starts at t = 1 s here (ramped in over
# 2 s) so the controller has more to act on during the trip; run to 8 s (through the
# acceleration into the cruise, which starts near 4.2 s); 6 internal rope terms. Other values
# and simplifications as in car_rigid_lateral.yaml.
schema_version: 1
name: active_damper_lateral
description: >-
  Active guide-shoe dampers (one lateral force actuator per shoe, between the car and the rail,
  driven by the user's controller through sdsm.Simulation; zero without one) on the rigid-body
  elevator car of car_rigid_lateral: lateral and rotational vibration on top and bottom guide
  shoes (spring plus damper each), hung at a hitch above its centre of mass from a tensioned-beam
  hoist rope (EI = 20 N m^2), during a short 20 m downward trip, excited by building sway at
  the machine room (50 mm, 5 s) and a 1 mm guide-rail irregularity of 5 m wavelength at the
  shoes' rail ends. Parameter values are typical elevator data, not from one specific source:
  1.6 kg/m rope, car 1500 kg and 3000 kg m^2, shoes 6e4 N/m and 1.5e3 N s/m.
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
  rail_top_profile: {type: harmonic, amplitude: 0.001, frequency: 0.5, start_time: 1.0, ramp_time: 2.0}
  rail_bottom_profile: {type: harmonic, amplitude: 0.001, frequency: 0.5, phase: -3.7699111843077517, start_time: 1.0, ramp_time: 2.0}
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
    trials: 6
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
actuators:
  - {id: top_damper, point: car.top_shoe, direction: lateral, reaction: rail_top, description: Active damper at the top shoe.}
  - {id: bottom_damper, point: car.bottom_shoe, direction: lateral, reaction: rail_bottom, description: Active damper at the bottom shoe.}
excitations:
  - {type: motion, support: top, direction: lateral, displacement: sway}
  - {type: motion, support: rail_top, direction: lateral, displacement: rail_top_profile}
  - {type: motion, support: rail_bottom, direction: lateral, displacement: rail_bottom_profile}
initial:
  type: static
solver:
  start_time: 0.0
  end_time: 8.0
  output_step: 0.02
  method: DOP853
  rtol: 1.0e-7
  atol: 1.0e-9
output:
  grid_points: 41
modes:
  count: 6
