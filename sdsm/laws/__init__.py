"""Prescribed motion laws: position, velocity, acceleration and jerk as functions of time.

``LawSpec`` (and its member classes) describe a law in a case file; :func:`make_law` builds
the runtime :class:`Law`; :class:`Affine` combines laws (rope length = offset + travel).
"""
from sdsm.laws.base import Affine, Law
from sdsm.laws.factory import make_law
from sdsm.laws.specs import (
    ConstantLaw,
    HarmonicLaw,
    JerkLimitedLaw,
    LawSpec,
    LinearLaw,
    PolynomialLaw,
    TabulatedLaw,
)

__all__ = [
    "Affine",
    "ConstantLaw",
    "HarmonicLaw",
    "JerkLimitedLaw",
    "Law",
    "LawSpec",
    "LinearLaw",
    "PolynomialLaw",
    "TabulatedLaw",
    "make_law",
]
