"""Compiled strength, tension-limit and failure dispatchers, with NumPy reference twins.

``strength_update(model_id, par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e,
damage) -> (w_dis, deps_p, damage)`` advances the deviatoric stress S (Voigt xx, yy, zz,
xy, yz, zx; updated in place) over one increment dt; every model does, in its own unit:

1. Jaumann rotation S += (ΩS − SΩ)dt with Ω = ``spin`` (xy, yz, zx components of the
   spin tensor ½(L − Lᵀ));
2. elastic trial S += 2G(1 − D) dev(Δε), Δε = ``rate``·dt (strain-rate tensor D, Voigt
   tensor components, not engineering shears);
3. return to the model's yield surface at the EOS pressure p (compression positive).

It returns the dissipated specific energy (J/kg), the equivalent plastic strain increment
and the damage (unchanged except for models that own their damage, e.g. RHT, with ``sv``
its internal-variable row, ``eps_rate``, ``rho`` and ``e``). Damage D reduces the shear
modulus and the strength by (1 − D). The compiled branch lists are generated from the
registry (:mod:`rockblast.materials.dispatch`); the twins below look the units up.
"""

from __future__ import annotations

import numpy as np

from rockblast.materials.dispatch import failure_update, strength_update, tension_limited
from rockblast.materials.layout import FAILURE_NONE, STRENGTH_NONE
from rockblast.materials.registry import unit_of

__all__ = [
    "failure_update",
    "failure_update_numpy",
    "strength_update",
    "strength_update_numpy",
    "tension_limited",
    "tension_limited_numpy",
]


def strength_update_numpy(model_id, par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage):
    """Reference twin built on the units' twins (3×3 matrices); returns
    (S_new, w_dis, deps_p, damage) and updates the internal variables ``sv`` in place."""
    if model_id == STRENGTH_NONE:
        return np.zeros(6), 0.0, 0.0, damage
    unit = unit_of("strength", model_id)
    if unit is None:
        return np.full(6, np.nan), 0.0, 0.0, damage
    s_new, sv_new, w, dep, dmg = unit.update_np(
        par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage
    )
    if sv_new is not sv:
        sv[:] = sv_new
    return s_new, w, dep, dmg


def tension_limited_numpy(model_id, par, damage, eps_rate, p):
    """Twin of :func:`tension_limited`."""
    unit = unit_of("strength", model_id)
    if unit is None or unit.tension_limit_np is None:
        return p
    return max(p, float(unit.tension_limit_np(par, damage, eps_rate)))


def failure_update_numpy(failure_id, fpar, S, p, rate, dt, damage):
    """Twin of :func:`failure_update`; returns (S_new, damage)."""
    unit = None if failure_id == FAILURE_NONE else unit_of("failure", failure_id)
    if unit is None:
        return np.array(S, dtype=float), damage
    return unit.update_np(fpar, S, p, rate, dt, damage)
