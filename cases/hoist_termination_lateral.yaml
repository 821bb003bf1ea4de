# yaml-language-server: $schema=../schemas/case.schema.json
#
# The rope bending at the terminations of an elevator hoist rope (GitHub issue 13, item 5):
# car_rigid_lateral's car, guide shoes, trip and excitations, with the hoist rope clamped at
# both ends and its end bending moment resolved by boundary-layer terms.
#
#   machine room  x = 0 ---- hoist.start joined laterally to `top` (building sway), slope held
#        |  hoist: beam, orientation down, l(t) = 10 m + travel(t) (10 to 30 m),
#        |  P(x, t) = (m_car + rho (l - x)) (g - a): kappa = sqrt(P / EI) = 27 1/m,
#        |  kappa l = 280 to 800 over the trip
#   car.hitch [0, -1.6] ---- hoist.end clamped into the car (slope_join: w_x = -theta)
#   car.top_shoe / car.bottom_shoe ---- shoes ---- rails (as in car_rigid_lateral)
#
# The terminations: the rope is clamped into the car at the hitch (a wedge socket turns with
# the car) and its lateral slope is held at the sheave (the groove); each end then has a
# boundary layer of width 1 / kappa = 4 cm that holds its whole bending moment. 3 rates per
# end over the trip's range of kappa l and 6 internal terms: 20 functions; the end moments
# are the reactions at the slope coordinates (components/hoist/end_moment_start, _end), and
# the bending stress of an outer wire, sigma_b = E_w (delta / 2) M / EI, is written at both
# ends with its rainflow table (components/hoist/termination). Measured: the end moments
# agree with those of 6 rates and 24 internal terms (44 functions) to 4e-5 of their largest
# value over the run, where the plain basis's EI w'' at the end needs about kappa l terms.
# The integrator is fixed-step generalized-alpha with the high modes annihilated
# (spectral_radius 0): the layer terms are stiff (their frequencies are 1e4 rad/s), an
# explicit method would need tiny steps, and undamped unresolved layer modes would ring in the
# reactions.
#
# Values: as car_rigid_lateral (4 x 10 mm ropes, 1.6 kg/m, EI = 4 x 5 N m^2; car 1500 kg,
# 3000 kg m^2; shoes 6e4 N/m, 1.5e3 N s/m), typical elevator data, not from one specific
# source; outer wire diameter 0.6 mm (an 8 x 19 Seale rope of 10 mm has outer wires of about
# 0.06 d), wire modulus 196 GPa (the termination default).
schema_version: 1
name: hoist_termination_lateral
description: >-
  Rope bending at the terminations of an elevator hoist rope: the rigid-body car on guide
  shoes of car_rigid_lateral (short 20 m trip, building sway and a rail irregularity), with
  the hoist rope (4 x 10 mm, EI = 20 N m^2, kappa l = 280 to 800) clamped into the car at the
  hitch and held in slope at the sheave, boundary-layer terms at both ends (20 functions), and
  the outer-wire bending stress at both terminations with its rainflow table. Values are
  typical elevator data, not from one specific source.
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
    trials: 6
    boundary_layer: {rates: 3}   # kappa l changes threefold over the trip
    termination: {wire_diameter: 0.6e-3}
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
  - {type: slope_join, point: hoist.end, body: car.hitch}
  - {type: fixed_slope, point: hoist.start}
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
  method: generalized_alpha
  max_step: 0.005
  spectral_radius: 0.0
output:
  grid_points: 41
modes:
  count: 6
