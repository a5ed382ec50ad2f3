"""The compiled EOS point function that every solver calls, and its NumPy reference.

``eos_pressure_sound(model_id, par, rho, e) -> (p, c)`` dispatches on the model id (the
``ID`` of each EOS module) over a flattened parameter row (``Model.to_array()``);
e is specific internal energy (J/kg), p in Pa, c in m/s from
c² = ∂p/∂ρ|_e + (p/ρ²)∂p/∂e|_ρ floored at ``C2_FLOOR``. ``EOS_NONE`` gives (0, 0).
An unknown id gives (NaN, NaN) so that the solver's instability guard catches it.
The compiled branch list is generated from the registry (:mod:`..dispatch`).
"""

from __future__ import annotations

import numpy as np

from rockblast.materials.dispatch import eos_pressure_sound
from rockblast.materials.eos.common import C2_FLOOR
from rockblast.materials.layout import EOS_NONE
from rockblast.materials.registry import unit_of

__all__ = ["eos_pressure_sound", "eos_pressure_sound_numpy"]


def eos_pressure_sound_numpy(model_id, par, rho, e):
    """Vectorised reference twin of :func:`eos_pressure_sound` (arrays broadcast)."""
    rho = np.asarray(rho, dtype=np.float64)
    e = np.asarray(e, dtype=np.float64)
    shape = np.broadcast(rho, e).shape
    if model_id == EOS_NONE:
        return np.zeros(shape), np.zeros(shape)
    unit = unit_of("eos", model_id)
    if unit is None:
        return np.full(shape, np.nan), np.full(shape, np.nan)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        p, c2 = unit.update_np(np.asarray(par, dtype=np.float64), rho, e)
    p = np.broadcast_to(p, shape).astype(np.float64)
    return p, np.asarray(np.sqrt(np.maximum(np.broadcast_to(c2, shape), C2_FLOOR)))
