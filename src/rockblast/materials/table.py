"""The material table: every material flattened to arrays before compiled code sees it.

Rows are indexed by the per-particle material id (``state.mat``). Models come either
from :class:`rockblast.materials.material.Material` (via ``flatten()``) or as raw model
dataclasses in a :class:`SolverMaterial`, which also carries the per-material numerics
(artificial viscosity α, β and artificial-stress ε).

``props`` columns (see the constants): AV α, β; artificial-stress ε; pressure floor
p_min (tension cut-off, damage aside); shear modulus G (for the P-wave speed in the time
step and the viscous boundary); programmed-burn BETA (−1: no burn), D, 1 − V_CJ; ρ0;
adaptive smoothing length (1: h follows (m/ρ)^(1/dim), the default for fluids and gases,
whose density changes by orders of magnitude; 0: h fixed, the default for solids).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from rockblast.errors import InputError
from rockblast.materials.eos.jwl import ID as EOS_JWL
from rockblast.materials.layout import (
    EOS_NONE,
    FAILURE_NONE,
    N_EOS_PAR,
    N_FAILURE_PAR,
    N_STRENGTH_PAR,
    STRENGTH_NONE,
)
from rockblast.materials.material import flat_row
from rockblast.materials.registry import load_models

ALPHA, BETA, AS_EPS, P_MIN, SHEAR, BURN_BETA, BURN_D, BURN_1MVCJ, RHO0, ADAPT_H = range(10)
N_PROPS = 10
NO_FLOOR = -1e300


@dataclass(frozen=True)
class SolverMaterial:
    """A material for the solver from raw model dataclasses, with numerics options.

    ``av_alpha``/``av_beta`` None: α = β = 1 for solids, α = 1, β = 2 for fluids and gases
    (strong shocks); ``as_eps`` None: 0.3 for materials with strength, 0 otherwise.
    """

    name: str
    eos: Any
    strength: Any = None
    failure: Any = None
    burn: Any = None
    av_alpha: float | None = None
    av_beta: float | None = None
    as_eps: float | None = None
    p_min: float | None = None
    adaptive_h: bool | None = None


def _shear(strength) -> float:
    for key in ("shear_modulus", "G"):
        g = getattr(strength, key, None)
        if g is not None:
            return float(g)
    return 0.0


def _unit(kind: str, model, material: str):
    """The registered unit of ``model`` (None: no model); an unregistered model is refused
    here, at set-up, rather than poisoning the run with NaN in the compiled dispatcher."""
    if model is None:
        return None
    unit = load_models()[kind].get(getattr(model, "MODEL", None))
    if unit is None or not isinstance(model, unit.params):
        raise InputError(
            f"{kind}.model",
            getattr(model, "MODEL", type(model).__name__),
            f"material {material!r}: not a registered {kind} model (registry.MODEL_MODULES)",
        )
    return unit


class MaterialTable:
    """Arrays ``eos_id``, ``eos_par``, ``strength_id``, ``strength_par``, ``failure_id``,
    ``failure_par``, ``props`` (nmat rows) and the ``names`` list."""

    def __init__(self, materials):
        mats = list(materials)
        if not mats:
            raise ValueError("at least one material is needed")
        n = len(mats)
        self.names = []
        self.eos_id = np.zeros(n, dtype=np.int64)
        self.eos_par = np.zeros((n, N_EOS_PAR))
        self.strength_id = np.zeros(n, dtype=np.int64)
        self.strength_par = np.zeros((n, N_STRENGTH_PAR))
        self.failure_id = np.zeros(n, dtype=np.int64)
        self.failure_par = np.zeros((n, N_FAILURE_PAR))
        self.props = np.zeros((n, N_PROPS))
        self.nsv = 0
        for i, m in enumerate(mats):
            self._add(i, m)

    def _add(self, i: int, m) -> None:
        if getattr(m, "kind", None) == "bonded":
            # a bonded-particle rock has DEM micro-parameters, no EOS or strength: as a
            # continuum it would be a fluid with no pressure (issue 13)
            raise InputError(
                "material",
                m.name,
                "a bonded-particle (DEM) rock cannot fill an SPH or FEM region: it has no "
                "equation of state or strength; use a continuum rock there",
            )
        spec = (
            m
            if isinstance(m, SolverMaterial)
            else SolverMaterial(
                name=m.name, eos=m.eos, strength=m.strength, failure=m.failure, burn=m.burn
            )
        )
        self.names.append(spec.name)
        self.eos_id[i], self.eos_par[i] = flat_row(spec.eos, N_EOS_PAR, EOS_NONE)
        self.strength_id[i], self.strength_par[i] = flat_row(
            spec.strength, N_STRENGTH_PAR, STRENGTH_NONE
        )
        self.failure_id[i], self.failure_par[i] = flat_row(
            spec.failure, N_FAILURE_PAR, FAILURE_NONE
        )
        s_unit = _unit("strength", spec.strength, spec.name)
        e_unit = _unit("eos", spec.eos, spec.name)
        _unit("failure", spec.failure, spec.name)
        self.nsv = max(self.nsv, len(s_unit.state) if s_unit else 0)
        solid = spec.strength is not None
        pr = self.props[i]
        pr[ALPHA] = 1.0 if spec.av_alpha is None else spec.av_alpha
        pr[BETA] = (1.0 if solid else 2.0) if spec.av_beta is None else spec.av_beta
        pr[AS_EPS] = (0.3 if solid else 0.0) if spec.as_eps is None else spec.as_eps
        pr[SHEAR] = _shear(spec.strength)
        pr[RHO0] = self.eos_par[i, 0]
        pr[ADAPT_H] = float((not solid) if spec.adaptive_h is None else spec.adaptive_h)
        # the strength model's pressure floor first, then the EOS's (JWL: no tension)
        floor = NO_FLOOR
        if s_unit is not None and s_unit.pressure_floor is not None:
            floor = s_unit.pressure_floor(self.strength_par[i])
        elif e_unit is not None and e_unit.pressure_floor is not None:
            floor = e_unit.pressure_floor(self.eos_par[i])
        pr[P_MIN] = floor if spec.p_min is None else spec.p_min
        pr[BURN_BETA] = -1.0
        if spec.burn is not None:
            if self.eos_id[i] != EOS_JWL:
                raise ValueError(f"material {spec.name}: programmed burn needs a JWL EOS")
            rho0 = self.eos_par[i, 0]
            pr[BURN_BETA] = float(spec.burn.beta)
            pr[BURN_D] = spec.burn.D
            pr[BURN_1MVCJ] = spec.burn.P_CJ / (rho0 * spec.burn.D**2)

    @property
    def nmat(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        return self.names.index(name)

    def has_strength(self) -> np.ndarray:
        return self.strength_id != STRENGTH_NONE
