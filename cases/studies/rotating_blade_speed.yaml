# yaml-language-server: $schema=../../schemas/study.schema.json
#
# The steel blade of cases/rotating_timoshenko_beam.yaml at three steady hub speeds (the speed
# law replaced by a constant, from rest): first chordwise frequency and the largest root
# bending moment, shear force and axial force of the linearized response.
#   sdsm sweep cases/studies/rotating_blade_speed.yaml --workers 2 -o outputs/rotating_blade
description: Hub speed of the rotating steel blade; first frequency and root loads.
base: ../rotating_timoshenko_beam.yaml
parameters:
  - path: components.blade.hub_speed
    values: [0.0, 40.0, 80.0]
  - path: solver.end_time
    values: [0.2]
combine: grid
metrics:
  - {name: f1, quantity: first_frequency}
  - {name: root_moment, quantity: rotating_beams.blade.bending_moment, at: 0.0, reduce: max_abs}
  - {name: root_shear, quantity: rotating_beams.blade.shear_force, at: 0.0, reduce: max_abs}
  - {name: root_axial, quantity: rotating_beams.blade.axial_force, at: 0.0, reduce: max}
