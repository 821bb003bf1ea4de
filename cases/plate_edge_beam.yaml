# yaml-language-server: $schema=../schemas/case.schema.json
#
# The example of Wu and Zhu (2017, J. Vib. Acoust. 140(1) 011006): a rectangular Kirchhoff
# plate simply supported on three edges, its fourth edge (y = b) free and stiffened by an
# Euler-Bernoulli edge beam, solved by the new global spatial discretization method. The
# dimensions are illustrative (a steel car-floor panel, 5 mm thick, with a 40 x 10 mm flat bar
# standing on the free edge: EI = 2.1e11 x 0.01 x 0.04^3 / 12 = 1.12e4 N m^2, 7850 x 0.0004 =
# 3.14 kg/m), not the paper's. `sdsm modes cases/plate_edge_beam.yaml` gives the first six
# frequencies; tests/test_cases.py checks them against the exact Levy solution
# (sdsm.reference.plates). `sdsm run`: a 700 N load (a person stepping on) suddenly applied
# near the free edge at (0.5, 0.6) m, free vibration about the bent shape, 0.1 s; fields under
# /plates/panel on a 21 x 17 grid.
schema_version: 1
name: plate_edge_beam
description: >-
  Steel plate 1.0 m x 0.8 m x 5 mm, simply supported on x = 0, x = a and y = 0, free edge
  y = b carrying a 40 x 10 mm steel flat bar (EI = 1.12e4 N m^2, 3.14 kg/m); a 700 N point
  load suddenly applied at (0.5, 0.6) m.
components:
  - type: plate
    id: panel
    length_x: 1.0
    length_y: 0.8
    thickness: 0.005
    youngs_modulus: 2.1e11
    poisson_ratio: 0.3
    density: 7850.0
    edges:
      x0: simply_supported
      xa: simply_supported
      y0: simply_supported
      yb: {condition: free, beam: {bending_stiffness: 1.12e4, linear_density: 3.14}}
    trials_x: 6
    trials_y: 10
    loads:
      - {type: point, x: 0.5, y: 0.6, force: 700.0}
initial: {type: rest}
solver:
  end_time: 0.1
  output_step: 0.0005
  method: generalized_alpha
output:
  grid: {panel: [21, 17]}
modes:
  count: 6
