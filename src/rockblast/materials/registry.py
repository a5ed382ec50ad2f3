"""The registry of material models: each model is one self-contained unit.

A *unit* (:class:`ModelUnit`) is declared once, in its model's module, as ``UNIT``:

- ``params``: the frozen parameter dataclass (SI, validated in ``__post_init__``) with
  ``MODEL`` (the name in library files), ``MODEL_ID`` (the integer the compiled code
  branches on) and ``PARAMS`` (the named layout: the attribute, or property, stored in
  each slot of the flattened float64 row; see :class:`ParamRow`);
- ``update_nb`` (an ``@njit(cache=True)`` function at module level) and its NumPy twin
  ``update_np``, with the signature of the kind (``SIGNATURES``);
- ``state``: the names of its per-point internal variables (the ``sv`` row);
- ``tension_limit_nb``/``_np``: the most negative pressure the model carries,
  ``(par, damage, eps_rate) -> p_t ≤ 0`` (None: no limit of its own);
- ``pressure_floor``: ``(row) -> p_min`` for the material table (None: no floor);
- ``own_pressure``: for a strength model that carries its own EOS (RHT's p–α),
  ``(par, rho, e, sv) -> p``, advancing the compaction it keeps in ``sv``; the point
  driver takes the pressure from it instead of an EOS (None: the material's EOS).

Registering a model is one line in ``MODEL_MODULES``. The compiled dispatchers that
branch on the id (Numba has no dynamic dispatch) are generated from this registry into
:mod:`rockblast.materials.dispatch` by :mod:`rockblast.materials.dispatch_source`; a test
keeps the two in sync. SPH, FEM and the point driver all call those dispatchers.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from rockblast.materials.layout import N_EOS_PAR, N_FAILURE_PAR, N_STRENGTH_PAR

KINDS = ("eos", "strength", "failure")
ROW_LENGTH = {"eos": N_EOS_PAR, "strength": N_STRENGTH_PAR, "failure": N_FAILURE_PAR}
SIGNATURES = {
    "eos": "(par, rho, e) -> (p, c²)",
    "strength": "(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage) -> (w, Δε_p, D)",
    "failure": "(par, S, p, rate, dt, damage) -> D",
}
# The modules that declare a UNIT: registering a model is one line here (the generated
# dispatchers list the models by id, whatever the order here).
MODEL_MODULES = (
    "rockblast.materials.eos.linear",
    "rockblast.materials.eos.polynomial",
    "rockblast.materials.eos.jwl",
    "rockblast.materials.eos.ideal_gas",
    "rockblast.materials.eos.mie_gruneisen",
    "rockblast.materials.strength.elastic",
    "rockblast.materials.strength.von_mises",
    "rockblast.materials.strength.drucker_prager",
    "rockblast.materials.strength.rht_update",
    "rockblast.materials.strength.jh2",
    "rockblast.materials.strength.soil_and_foam",
    "rockblast.materials.strength.failure",
)
BIG = 1e300  # compiled rows hold finite numbers: ±inf is stored as ±BIG


class ParamRow:
    """Mixin of parameter dataclasses: ``to_array()`` flattens ``PARAMS`` in order into a
    zero-padded float64 row of the kind's length (None → 0, ±inf → ±1e300)."""

    PARAMS: ClassVar[tuple[str, ...]] = ()
    KIND: ClassVar[str] = ""

    def to_array(self) -> np.ndarray:
        out = np.zeros(ROW_LENGTH[self.KIND], dtype=np.float64)
        for i, name in enumerate(self.PARAMS):
            v = getattr(self, name)
            v = 0.0 if v is None else float(v)
            out[i] = math.copysign(BIG, v) if math.isinf(v) else v
        return out


class StrengthRow(ParamRow):
    KIND: ClassVar[str] = "strength"


class FailureRow(ParamRow):
    KIND: ClassVar[str] = "failure"


@dataclass(frozen=True)
class ModelUnit:
    """One material model; see the module docstring."""

    kind: str
    params: type
    update_nb: Any
    update_np: Callable
    state: tuple[str, ...] = ()
    tension_limit_nb: Any = None
    tension_limit_np: Callable | None = None
    pressure_floor: Callable[[np.ndarray], float] | None = None
    own_pressure: Callable | None = None

    @property
    def id(self) -> int:
        return int(self.params.MODEL_ID)

    @property
    def name(self) -> str:
        return str(self.params.MODEL)

    def check(self) -> None:
        """The contract every unit keeps (raises ValueError naming what is wrong)."""
        where = f"material model {self.name!r}"
        if self.kind not in KINDS:
            raise ValueError(f"{where}: kind {self.kind!r} not in {KINDS}")
        if self.id <= 0:
            raise ValueError(f"{where}: id {self.id} must be > 0 (0 means none)")
        if not issubclass(self.params, ParamRow) or self.params.KIND != self.kind:
            raise ValueError(f"{where}: params must be a {self.kind} ParamRow")
        if not 0 < len(self.params.PARAMS) <= ROW_LENGTH[self.kind]:
            raise ValueError(f"{where}: PARAMS must name 1..{ROW_LENGTH[self.kind]} slots")
        if int(getattr(self.params, "NSV", 0)) != len(self.state):
            raise ValueError(f"{where}: NSV differs from the {len(self.state)} state names")
        fns = [self.update_nb] + ([self.tension_limit_nb] if self.tension_limit_nb else [])
        for fn in fns:
            if not hasattr(fn, "py_func") or "<locals>" in fn.py_func.__qualname__:
                raise ValueError(f"{where}: {fn} must be a module-level @njit function")
        if (self.tension_limit_nb is None) != (self.tension_limit_np is None):
            raise ValueError(f"{where}: a tension limit needs both its Numba and NumPy form")


UNITS: dict[str, dict[str, ModelUnit]] = {k: {} for k in KINDS}
EOS_MODELS: dict[str, type] = {}
STRENGTH_MODELS: dict[str, type] = {}
FAILURE_MODELS: dict[str, type] = {}
_BY_KIND = {"eos": EOS_MODELS, "strength": STRENGTH_MODELS, "failure": FAILURE_MODELS}
_loaded = False


def register(unit: ModelUnit, units: dict | None = None) -> ModelUnit:
    """Add ``unit`` to ``units`` (default: the package registry); ids and names unique."""
    unit.check()
    table = UNITS if units is None else units
    same = table[unit.kind]
    for other in same.values():
        if other.id == unit.id and other.name != unit.name:
            raise ValueError(f"{unit.kind} id {unit.id} taken by {other.name!r}")
    if unit.name in same and same[unit.name] is not unit:
        raise ValueError(f"{unit.kind} model {unit.name!r} registered twice")
    same[unit.name] = unit
    if units is None:
        _BY_KIND[unit.kind][unit.name] = unit.params
    return unit


def load_models(modules=MODEL_MODULES, units: dict | None = None) -> dict:
    """Import ``modules`` and register each one's ``UNIT``; the registry by kind.

    Called lazily (by the library, the material table, the twins, the generator): the
    model modules import this one, so it cannot import them when it is first loaded."""
    global _loaded
    package = units is None and modules is MODEL_MODULES
    if package and _loaded:
        return UNITS
    for mod in modules:
        register(importlib.import_module(mod).UNIT, units)
    _loaded = _loaded or package
    return UNITS if units is None else units


def models(kind: str) -> dict[str, type]:
    """Model name → parameter dataclass of every registered model of ``kind``."""
    load_models()
    return _BY_KIND[kind]


def units_by_id(kind: str, units: dict | None = None) -> list[ModelUnit]:
    """The registered units of ``kind`` sorted by id."""
    table = load_models() if units is None else units
    return sorted(table[kind].values(), key=lambda u: u.id)


def unit_for(params) -> ModelUnit:
    """The registered unit of a parameter dataclass (instance or class)."""
    return load_models()[params.KIND][params.MODEL]


def unit_of(kind: str, model_id: int) -> ModelUnit | None:
    """The registered unit of ``kind`` with ``model_id`` (None: no such model)."""
    for u in load_models()[kind].values():
        if u.id == model_id:
            return u
    return None
