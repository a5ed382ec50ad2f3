"""Equations of state: one module per model (its ``UNIT``: a frozen parameter dataclass,
a Numba scalar ``pressure_c2`` and its NumPy twin), listed in the
registry. Solvers call :func:`rockblast.materials.eos.compiled.eos_pressure_sound`.
"""

from rockblast.materials.eos.ideal_gas import IdealGasEOS
from rockblast.materials.eos.jwl import JWLEOS
from rockblast.materials.eos.linear import LinearEOS
from rockblast.materials.eos.mie_gruneisen import MieGruneisenEOS
from rockblast.materials.eos.polynomial import PolynomialEOS

__all__ = ["IdealGasEOS", "JWLEOS", "LinearEOS", "MieGruneisenEOS", "PolynomialEOS"]
