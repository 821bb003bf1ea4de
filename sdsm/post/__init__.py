"""Engineering post-processing of sdsm results: pure numpy/scipy functions.

Modules
-------
weighting
    ISO 2631-1 / ISO 8041 frequency weightings (Wk, Wd, ...) from their defining transfer
    functions, analog and digital.
ride
    ISO 18738-1 ride-quality measures of a lift car (peak-to-peak and A95 vibration,
    acceleration, deceleration, jerk).
traction
    Traction at a sheave (EN 81-20/50 ratio ``T1/T2 <= exp(f alpha)``, groove friction
    factors, margin over time).
safety
    Rope safety (safety factor over time, minimum tension, compression).
rainflow
    ASTM E1049-85 rainflow cycle counting.
evaluate
    The engineering results of a run (rope tensions, safety, fatigue, traction, ride),
    computed from its output arrays block by block and returned as a tree (:mod:`.tree`)
    that the output layer writes.
summary
    The run summary ``sdsm run`` prints (peak rope sway relative to the building, peak car
    accelerations, end tensions, compression, safety factors, traction margins, with ok/FAIL
    against their limits), computed from the Result in memory.
channels
    Named channels (``car.acceleration.lateral``, ``hoist.tension@top``, ...) read from a
    result HDF5 file.
"""
