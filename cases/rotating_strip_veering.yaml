# yaml-language-server: $schema=../schemas/case.schema.json
#
# Frequency veering of a rotating Timoshenko beam: a thick polyurethane strip (slenderness
# L / r = 69, as in the veering studies of rotating cantilevers) clamped at 0.1 m to a hub that
# spins up slowly from rest to 80 rad/s over 40 s, vibrating in the plane of rotation
# (chordwise), linearized about steady rotation at the speed of each instant.
#
#   sdsm modes cases/rotating_strip_veering.yaml --along 0:40:41
#
# At rest the third bending mode (19.7 Hz) lies below the first axial (stretching) mode
# (36.1 Hz). Centrifugal stiffening raises the bending frequency, and near 50 rad/s (t = 25 s)
# the two approach to 0.37 Hz without crossing: the Coriolis coupling of the axial and
# in-plane motion makes them veer, and the mode shapes are exchanged (the axial share of the
# kinetic energy of mode 3 goes from 0.2 % at 40 rad/s to 80 % at 60 rad/s, mode 4 the other
# way). Out of the plane (`plane: flapwise`, `--set components.0.plane=flapwise`) there is no
# such coupling and the two frequencies cross. The first chordwise frequency flattens out
# towards the tension-shear instability of the linearized beam at 103.6 rad/s (root axial force
# near kGA; the case is refused above it).
#
# Values: polyurethane E = 25 MPa, nu = 0.49, rho = 1200 kg/m^3, shear coefficient 5/6;
# section 50 mm x 50 mm, L = 1 m:
#   A = 2.5e-3 m^2, I = 5.2083e-7 m^4, rho A = 3.0 kg/m, rho I = 6.25e-4 kg m,
#   EA = 62500 N, EI = 13.0208 N m^2, kGA = (5/6) (25e6 / 2.98) 2.5e-3 = 17477.6 N.
# The strains at the veering speed are about 5 % at the root: the linear elastic model is a
# model problem here, not a material law for polyurethane. The hub plane is horizontal
# (no gravity on the beam). The slow spin-up (2 rad/s^2) keeps the Euler (tangential) load
# small: the run gives the linearized response, a chordwise tip deflection of a few cm. In
# `sdsm modes` the rate of the speed law enters as these Euler terms too: they change the
# frequencies by less than 1e-7 against steady rotation at the same speed (`hub_speed: 50.0`)
# and give damping ratios of order 1e-4 (the spin-up is not a steady state).
schema_version: 1
name: rotating_strip_veering
description: >-
  Thick polyurethane strip (1 m, 50 x 50 mm) clamped at 0.1 m to a hub spinning up from rest
  to 80 rad/s in 40 s: chordwise Timoshenko beam linearized about steady rotation, whose third
  bending and first axial frequencies veer near 50 rad/s.
laws:
  spin: {type: linear, initial: 0.0, speed: 2.0}
components:
  - type: timoshenko_beam
    id: strip
    length: 1.0
    hub_radius: 0.1
    hub_speed: spin
    plane: chordwise
    linear_density: 3.0
    rotary_inertia: 6.25e-4
    axial_stiffness: 62500.0
    shear_stiffness: 17477.6
    bending_stiffness: 13.0208
    trials: 10
initial:
  type: rest
solver:
  end_time: 40.0
  output_step: 0.04
  # stiff (axial and shear modes): implicit fixed steps, one per output step (21 per period
  # of the first mode), the modes far above damped numerically
  method: generalized_alpha
  spectral_radius: 0.5
output:
  grid_points: 21
modes:
  count: 5
