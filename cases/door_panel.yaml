# yaml-language-server: $schema=../schemas/case.schema.json
#
# An elevator car door panel under a harmonic point load: a steel sheet 0.9 m wide (x) and
# 2.1 m tall (y), 1.5 mm thick, hung from its track at the top edge and guided in the sill at
# the bottom edge (both taken as simply supported), its two vertical edges free and stiffened
# by 50 x 25 x 1.5 mm steel tubes welded along them (edge beams: I = 2.2e-8 m^4, EI = 2.1e11 x
# 2.2e-8 = 4.6e3 N m^2, mass 7850 x 2.25e-4 = 1.77 kg/m; closed section, Bredt: J = 4 A_m^2 t /
# perimeter = 5.4e-8 m^4, GJ = 8.1e10 x 5.4e-8 = 4.4e3 N m^2). A 20 N harmonic force at 12 Hz (a
# door operator's unbalance, ramped in over 0.2 s) acts at (0.3 m, 1.4 m); light viscous
# damping (60 N s/m^3, about 2 % of critical at 12 Hz). Values are typical, not from one
# source. `sdsm modes` gives the first frequencies, `sdsm run` the response on a 19 x 43 grid
# (displacement, velocity, Mx, My, Mxy, Qx, Qy under /plates/door).
schema_version: 1
name: door_panel
description: >-
  Elevator car door panel, steel 0.9 m x 2.1 m x 1.5 mm, simply supported at top and bottom,
  free vertical edges stiffened by 50 x 25 x 1.5 mm tubes (EI = 4.6e3 N m^2, GJ = 4.4e3 N m^2,
  1.77 kg/m), under
  a 20 N, 12 Hz point force at (0.3, 1.4) m.
laws:
  operator:
    type: harmonic
    amplitude: 20.0
    frequency: 12.0
    ramp_time: 0.2
components:
  - type: plate
    id: door
    length_x: 0.9
    length_y: 2.1
    thickness: 0.0015
    youngs_modulus: 2.1e11
    poisson_ratio: 0.3
    density: 7850.0
    damping: 60.0
    edges:
      x0: {condition: free, beam: {bending_stiffness: 4.6e3, linear_density: 1.77,
                                   torsional_stiffness: 4.4e3}}
      xa: {condition: free, beam: {bending_stiffness: 4.6e3, linear_density: 1.77,
                                   torsional_stiffness: 4.4e3}}
      y0: simply_supported
      yb: simply_supported
    trials_x: 6
    trials_y: 10
    loads:
      - {type: point, x: 0.3, y: 1.4, force: operator}
solver:
  end_time: 0.5
  output_step: 0.002
  method: generalized_alpha
output:
  grid: {door: [19, 43]}
modes:
  count: 6
