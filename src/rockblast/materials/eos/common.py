"""Pieces shared by the EOS modules: the sound-speed floor and the NumPy evaluation.

Every EOS module gives (p, c²) from the exact partial derivatives,
c² = ∂p/∂ρ|_e + (p/ρ²)·∂p/∂e|_ρ (the isentropic derivative, since de = (p/ρ²)dρ on an
isentrope), and the caller floors c² at ``C2_FLOOR``. c² can turn negative in tension
or in strongly expanded products; the floor keeps c real (never NaN) while being far
below any physical sound speed, so it never hides a real wave.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from rockblast.materials.registry import ParamRow, unit_for

C2_FLOOR = 1.0e-6  # (m/s)²: c >= 1 mm/s


class EOSMethods(ParamRow):
    """NumPy evaluation shared by the parameter dataclasses (through ``to_array`` and the
    model unit's ``update_np``, the vectorised ``(par, rho, e) -> (p, c2)``)."""

    KIND: ClassVar[str] = "eos"

    def pressure_c2(self, rho, e):
        """Pressure (Pa) and unfloored c² (m²/s²) for density rho (kg/m³), e (J/kg)."""
        rho = np.asarray(rho, dtype=np.float64)
        e = np.asarray(e, dtype=np.float64)
        return unit_for(self).update_np(self.to_array(), rho, e)

    def pressure(self, rho, e):
        """Pressure (Pa)."""
        return self.pressure_c2(rho, e)[0]

    def sound_speed(self, rho, e):
        """Sound speed (m/s) with c² floored at ``C2_FLOOR``."""
        return np.sqrt(np.maximum(self.pressure_c2(rho, e)[1], C2_FLOOR))
