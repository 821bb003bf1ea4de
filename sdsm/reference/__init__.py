"""Exact reference solutions (README, The method §7) for tests, benchmarks and the README."""
from sdsm.reference.characteristics import (
    moving_string_displacement,
    moving_string_slope,
    moving_string_velocity,
)
from sdsm.reference.exact import (
    clamped_clamped_beam_frequencies,
    hanging_rod_static,
    hanging_rope_frequencies,
    rod_end_mass_frequencies,
    tensioned_pinned_beam_frequencies,
)
from sdsm.reference.guided import GuideRope, HungRope, guided_conveyance_frequencies

__all__ = [
    "GuideRope",
    "HungRope",
    "clamped_clamped_beam_frequencies",
    "guided_conveyance_frequencies",
    "hanging_rod_static",
    "hanging_rope_frequencies",
    "moving_string_displacement",
    "moving_string_slope",
    "moving_string_velocity",
    "rod_end_mass_frequencies",
    "tensioned_pinned_beam_frequencies",
]
