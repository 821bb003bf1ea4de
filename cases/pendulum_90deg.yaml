# yaml-language-server: $schema=../schemas/case.schema.json
# A rigid pendulum in large rotation: a uniform bar pinned at one end, released from rest
# horizontal (90 degrees from the hanging position). Exact period 4 K(1/2) / omega_0 with
# omega_0^2 = 3 g / (2 L) (K the complete elliptic integral of the first kind): for L = 1 m,
# g = 9.81 m/s^2, T = 1.93333 s; tests/test_cases.py checks the run against the exact motion
# (Jacobi elliptic functions) at every output time.
name: pendulum_90deg
description: >-
  Uniform bar (L = 1 m, m = 2 kg, I = m L^2 / 12 about its centre) on a revolute joint to the
  ground at the origin, released at rest horizontal; two periods.
gravity: 9.81
components:
  - type: planar_body
    id: bar
    mass: 2.0                  # kg
    inertia: 0.1666666666666667  # kg m^2 about the centre of mass (m L^2 / 12)
    position: [0.5, 0.0]       # m, centre of mass at the start (bar along +x)
    angle: 0.0                 # rad
    points:
      pivot: [-0.5, 0.0]       # m, body frame: the end of the bar
interfaces:
  - type: revolute
    id: pin
    points: [bar.pivot, ground]
    at: [0.0, 0.0]             # m
solver:
  method: dae_RK45
  end_time: 3.87               # s, just over two periods
  output_step: 0.01            # s
  rtol: 1.0e-10
  atol: 1.0e-12
