"""The runtime law of a ``rail`` excitation (a rail profile seen at a moving shoe)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from sdsm.case.schema import HarmonicProfile
from sdsm.errors import BuildError, CaseError
from sdsm.laws.rail import HarmonicRail, RailLaw
from sdsm.laws.tabulated import load_tabulated


def rail_law(exc, position, base_dir: Path, t_span, where: tuple) -> RailLaw:
    """:class:`RailLaw` of the excitation ``exc`` (key path ``where``) with its position signal
    ``position``; a tabulated profile must cover the shoe's positions over the run (sampled at
    2001 times)."""
    spec = exc.profile
    if isinstance(spec, HarmonicProfile):
        return RailLaw(HarmonicRail(spec.amplitude, spec.wavelength, spec.phase), position,
                       exc.offset)
    path = Path(spec.file)
    try:
        profile = load_tabulated(path if path.is_absolute() else base_dir / path,
                                 time_column=spec.position_column,
                                 value_column=spec.value_column, skip_header=spec.skip_header,
                                 scale=spec.scale)
    except CaseError as error:  # keyed by the profile's file, so that it is located
        if error.key is not None:
            raise
        raise CaseError(str(error), key=tuple(where) + ("profile", "file")) from None
    law = RailLaw(profile, position, exc.offset)
    times = np.linspace(t_span[0], t_span[1], 2001)
    s = law.positions(times)
    lo, hi = profile.domain
    outside = (s < lo) | (s > hi)
    if outside.any():
        k = int(np.argmax(outside))
        raise BuildError(
            f"the rail profile '{spec.file}' covers positions [{lo:g}, {hi:g}] m "
            f"but the shoe at support '{exc.support}' is at {s[k]:.6g} m at t = {times[k]:.6g} s "
            "(extend the table or shorten the trip)", key=where + ("profile",))
    return law
