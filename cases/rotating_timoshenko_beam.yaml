# yaml-language-server: $schema=../schemas/case.schema.json
#
# A steel blade clamped to a hub that spins up: a rotating planar Timoshenko beam vibrating in
# the plane of rotation (chordwise), linearized about steady rotation at the speed of each
# instant (sdsm.components.timoshenko).
#
#   hub (radius R = 0.2 m) --- root (clamped) ======== blade, L = 1 m ======== tip (free)
#
# Section 20 mm x 5 mm (5 mm in the plane of vibration), steel E = 200 GPa, nu = 0.3,
# rho = 7850 kg/m^3, shear coefficient k = 5/6:
#   A = 1e-4 m^2, I = 20 mm * (5 mm)^3 / 12 = 2.0833e-10 m^4,
#   rho A = 0.785 kg/m, rho I = 1.6354e-6 kg m, EA = 2.0e7 N, EI = 41.667 N m^2,
#   kGA = (5/6) (200e9 / 2.6) 1e-4 = 6.4103e6 N.
# The frequency scale sqrt(EI / (rho A L^4)) is 7.286 rad/s, so the dimensionless speed
# T = Omega / 7.286 rad/s; the hub speed rises linearly from rest to 87.4 rad/s (T = 12,
# 835 rpm) over 2 s (43.7 rad/s^2). The critical speed of the linearized beam (the tension-shear
# instability, root axial force near kGA) is far above, ~3400 rad/s.
#
#   sdsm modes cases/rotating_timoshenko_beam.yaml --at 2        (at full speed)
#   sdsm modes cases/rotating_timoshenko_beam.yaml --along 0:2:13 (frequencies along the spin-up)
#   sdsm run cases/rotating_timoshenko_beam.yaml                  (the linearized response)
#
# At rest the first three chordwise frequencies are those of the Timoshenko cantilever
# (3.51, 22.0, 61.5 times 7.286 rad/s); the centrifugal stiffening raises them and the in-plane
# softening lowers the first (Lambda_c^2 = Lambda_f^2 - T^2 in the Euler-Bernoulli limit).
schema_version: 1
name: rotating_timoshenko_beam
description: >-
  Steel blade (1 m, 20 x 5 mm) clamped at 0.2 m to a hub spinning up from rest to 87.4 rad/s
  in 2 s; chordwise vibration of a Timoshenko beam linearized about steady rotation.
laws:
  spin: {type: linear, initial: 0.0, speed: 43.7}
components:
  - type: timoshenko_beam
    id: blade
    length: 1.0
    hub_radius: 0.2
    hub_speed: spin
    plane: chordwise
    linear_density: 0.785
    rotary_inertia: 1.6354e-6
    axial_stiffness: 2.0e7
    shear_stiffness: 6.4103e6
    bending_stiffness: 41.667
    trials: 12
initial:
  type: rest
solver:
  end_time: 2.0
  output_step: 0.002
  # the axial and shear modes (up to ~1e6 rad/s) make the model stiff: an implicit scheme
  # with fixed steps (one per output step, 30 per period of the first mode), numerical
  # damping of the modes far above the first bending ones
  method: generalized_alpha
  spectral_radius: 0.5
modes:
  count: 4
