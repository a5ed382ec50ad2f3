"""Writes :mod:`rockblast.materials.dispatch`, the compiled dispatchers, from the registry.

Numba compiles no dynamic dispatch (no function tables, no virtual calls), so the
functions that every solver calls must branch on the integer model id. Rather than a
branch list edited by hand per model, the branches are generated from the registered
units (:mod:`rockblast.materials.registry`) into a plain module in the package: a real
file, so that ``@njit(cache=True)`` caches it like any other, and the compiled code is
the same if-chain as a hand-written one (no closures, no first-class function types,
no change in compile time). A test fails when the file and the registry differ.

After registering a model::

    PYTHONPATH=src python -m rockblast.materials.dispatch_source
"""

from __future__ import annotations

import sys
from pathlib import Path

from rockblast.materials.registry import load_models, units_by_id

TARGET = Path(__file__).with_name("dispatch.py")

_HEAD = '''"""Compiled dispatchers over every registered material model. GENERATED: do not edit.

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

'''

_EOS = '''

@njit(cache=True, error_model="numpy")
def eos_pressure_sound(model_id, par, rho, e):
    """Pressure (Pa) and sound speed (m/s) of one point; see the module docstring."""
    if model_id == 0:
        return 0.0, 0.0
{branches}    else:
        return math.nan, math.nan
    return p, math.sqrt(max(c2, C2_FLOOR))
'''

_STRENGTH = '''

@njit(cache=True, inline="always", error_model="numpy")
def strength_update(model_id, par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage):
    """Deviatoric stress update of one point; see the module docstring."""
    if model_id == 0:
        for i in range(6):
            S[i] = 0.0
        return 0.0, 0.0, damage
{branches}    for i in range(6):
        S[i] = math.nan
    return 0.0, 0.0, damage
'''

_TENSION = '''

@njit(cache=True, inline="always", error_model="numpy")
def tension_limited(model_id, par, damage, eps_rate, p):
    """p limited by the strength model's own tension limit; see the module docstring."""
{branches}    return p
'''

_FAILURE = '''

@njit(cache=True, inline="always", error_model="numpy")
def failure_update(model_id, par, S, p, rate, dt, damage):
    """Damage after the failure model's update of one point; see the module docstring."""
{branches}    return damage
'''


def _alias(kind: str, uid: int) -> str:
    return f"_{kind}_{uid}"


def render(units: dict | None = None) -> str:
    """The text of dispatch.py for ``units`` (default: the package registry)."""
    table = load_models() if units is None else units
    imports = [("rockblast.materials.eos.common", "C2_FLOOR", "")]

    def use(kind, u, fn):
        alias = _alias(kind, u.id)
        imports.append((fn.py_func.__module__, fn.py_func.__name__, alias))
        return alias

    eos = ""
    for u in units_by_id("eos", table):
        fn = use("eos", u, u.update_nb)
        eos += f"    elif model_id == {u.id}:\n        p, c2 = {fn}(par, rho, e)\n"
    strength = tension = ""
    for u in units_by_id("strength", table):
        fn = use("strength", u, u.update_nb)
        strength += (
            f"    if model_id == {u.id}:\n"
            f"        return {fn}(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage)\n"
        )
        if u.tension_limit_nb is not None:
            lim = use("tension", u, u.tension_limit_nb)
            tension += (
                f"    if model_id == {u.id}:\n        return max(p, {lim}(par, damage, eps_rate))\n"
            )
    failure = ""
    for u in units_by_id("failure", table):
        fn = use("failure", u, u.update_nb)
        failure += f"    if model_id == {u.id}:\n        return {fn}(par, S, p, rate, dt, damage)\n"
    lines = []
    for mod, name, alias in sorted(imports):
        lines.append(f"from {mod} import {name}" + (f" as {alias}" if alias else ""))
    return (
        _HEAD
        + "\n".join(lines)
        + "\n"
        + _EOS.format(branches=eos)
        + _STRENGTH.format(branches=strength)
        + _TENSION.format(branches=tension)
        + _FAILURE.format(branches=failure)
    )


def main() -> int:
    text = render()
    if TARGET.exists() and TARGET.read_text() == text:
        print(f"{TARGET} is up to date")
        return 0
    TARGET.write_text(text)
    print(f"wrote {TARGET}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
