"""Compiled dispatchers over every registered material model. GENERATED: do not edit.

Written by ``python -m rockblast.materials.dispatch_source`` from the model units of
:mod:`rockblast.materials.registry` (tests/test_material_conformance.py checks that this
file matches the registry). Each function branches on the model id; id 0 is "none".

- ``eos_pressure_sound(id, par, rho, e) -> (p, c)``: c² floored at ``C2_FLOOR``; none:
  (0, 0); unknown id: (NaN, NaN), caught by the solvers' instability guard.
- ``strength_update(id, par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage)
  -> (w_dis, deps_p, damage)``: S (and sv) in place; none: S = 0; unknown: S = NaN.
- ``tension_limited(id, par, damage, eps_rate, p) -> p``: max(p, the model's tension
  limit) for models that own one, else p unchanged.
- ``failure_update(id, par, S, p, rate, dt, damage) -> damage``; none: unchanged.
"""

from __future__ import annotations

import math

from numba import njit

from rockblast.materials.eos.common import C2_FLOOR
from rockblast.materials.eos.ideal_gas import pressure_c2 as _eos_4
from rockblast.materials.eos.jwl import pressure_c2 as _eos_3
from rockblast.materials.eos.linear import pressure_c2 as _eos_1
from rockblast.materials.eos.mie_gruneisen import pressure_c2 as _eos_5
from rockblast.materials.eos.polynomial import pressure_c2 as _eos_2
from rockblast.materials.strength.drucker_prager import update_nb as _strength_3
from rockblast.materials.strength.elastic import update_nb as _strength_1
from rockblast.materials.strength.failure import update_nb as _failure_1
from rockblast.materials.strength.jh2 import jh2_strength_update as _strength_5
from rockblast.materials.strength.jh2 import tension_limit as _tension_5
from rockblast.materials.strength.rht import tensile_pressure_limit as _tension_4
from rockblast.materials.strength.rht_update import rht_strength_update as _strength_4
from rockblast.materials.strength.soil_and_foam import update_nb as _strength_6
from rockblast.materials.strength.von_mises import update_nb as _strength_2


@njit(cache=True, error_model="numpy")
def eos_pressure_sound(model_id, par, rho, e):
    """Pressure (Pa) and sound speed (m/s) of one point; see the module docstring."""
    if model_id == 0:
        return 0.0, 0.0
    elif model_id == 1:
        p, c2 = _eos_1(par, rho, e)
    elif model_id == 2:
        p, c2 = _eos_2(par, rho, e)
    elif model_id == 3:
        p, c2 = _eos_3(par, rho, e)
    elif model_id == 4:
        p, c2 = _eos_4(par, rho, e)
    elif model_id == 5:
        p, c2 = _eos_5(par, rho, e)
    else:
        return math.nan, math.nan
    return p, math.sqrt(max(c2, C2_FLOOR))


@njit(cache=True, inline="always", error_model="numpy")
def strength_update(model_id, par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage):
    """Deviatoric stress update of one point; see the module docstring."""
    if model_id == 0:
        for i in range(6):
            S[i] = 0.0
        return 0.0, 0.0, damage
    if model_id == 1:
        return _strength_1(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage)
    if model_id == 2:
        return _strength_2(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage)
    if model_id == 3:
        return _strength_3(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage)
    if model_id == 4:
        return _strength_4(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage)
    if model_id == 5:
        return _strength_5(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage)
    if model_id == 6:
        return _strength_6(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage)
    for i in range(6):
        S[i] = math.nan
    return 0.0, 0.0, damage


@njit(cache=True, inline="always", error_model="numpy")
def tension_limited(model_id, par, damage, eps_rate, p):
    """p limited by the strength model's own tension limit; see the module docstring."""
    if model_id == 4:
        return max(p, _tension_4(par, damage, eps_rate))
    if model_id == 5:
        return max(p, _tension_5(par, damage, eps_rate))
    return p


@njit(cache=True, inline="always", error_model="numpy")
def failure_update(model_id, par, S, p, rate, dt, damage):
    """Damage after the failure model's update of one point; see the module docstring."""
    if model_id == 1:
        return _failure_1(par, S, p, rate, dt, damage)
    return damage
