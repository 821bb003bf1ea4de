# yaml-language-server: $schema=../../schemas/study.schema.json
#
# The seed example's plate with three edge beams of increasing bending stiffness (a flat bar
# 20, 40 and 60 mm high on the free edge: EI ~ h^3): first frequency, peak deflection and
# peak bending moments under the suddenly applied 700 N step load.
#   sdsm sweep cases/studies/plate_edge_beam_sweep.yaml --workers 2 -o outputs/plate_edge_beam_sweep
description: Edge-beam bending stiffness of the SS-SS-SS plate with a beam on its free edge.
base: ../plate_edge_beam.yaml
combine: grid
parameters:
  - path: components.panel.edges.yb.beam.bending_stiffness
    values: [1.4e3, 1.12e4, 3.78e4]
metrics:
  - name: f1
    quantity: first_frequency
  - name: w_max
    quantity: plates.panel.displacement
    reduce: max_abs
  - name: Mx_max
    quantity: plates.panel.Mx
    reduce: max_abs
  - name: My_max
    quantity: plates.panel.My
    reduce: max_abs
