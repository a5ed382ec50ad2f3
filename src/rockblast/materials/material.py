"""A material: density, EOS, strength, failure, burn, with its source, frozen and in SI."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rockblast.errors import InputError
from rockblast.materials.burn import ProgrammedBurn
from rockblast.materials.eos.jwl import ID as EOS_JWL
from rockblast.materials.layout import (
    EOS_NONE,
    FAILURE_NONE,
    N_EOS_PAR,
    N_FAILURE_PAR,
    N_STRENGTH_PAR,
    STRENGTH_NONE,
)
from rockblast.materials.validation import POSITIVE, check_range

KINDS = ("explosive", "rock", "stemming", "soil", "air", "concrete", "bonded")
_RHO_TOL = 1e-9


def flat_row(model, n: int, none_id: int):
    """(model id, parameter row of length n) of one model for the compiled solvers; a
    missing model gives ``none_id`` and zeros, shorter layouts are zero-padded."""
    if model is None:
        return none_id, np.zeros(n)
    arr = np.asarray(model.to_array(), dtype=np.float64).ravel()
    if arr.size > n:
        raise ValueError(f"{type(model).__name__}.to_array() longer than {n}")
    out = np.zeros(n)
    out[: arr.size] = arr
    return int(model.MODEL_ID), out


@dataclass(frozen=True)
class Material:
    """One library material. ``eos``/``strength``/``failure`` are registered model dataclasses
    (or None); explosives carry ``burn`` and a JWL EOS; bonded-particle rocks carry their
    DEM micro-parameters in ``extra["bonded"]``.
    """

    name: str
    kind: str
    density: float
    eos: Any = None
    strength: Any = None
    failure: Any = None
    burn: ProgrammedBurn | None = None
    source: str = ""
    notes: str = ""
    extra: dict = field(default_factory=dict, hash=False, compare=False)

    def __post_init__(self):
        if self.kind not in KINDS:
            raise InputError("kind", self.kind, f"must be one of {', '.join(KINDS)}")
        object.__setattr__(self, "density", check_range("density", self.density, POSITIVE))
        if not self.source.strip():
            raise InputError("source", self.source, "every material must cite its source")
        rho0 = getattr(self.eos, "rho0", None)
        if rho0 is not None and abs(rho0 / self.density - 1.0) > _RHO_TOL:
            raise InputError("eos.rho0", rho0, f"differs from the density {self.density:g}")
        if self.kind == "explosive":
            self._check_explosive()
        elif self.burn is not None:
            raise InputError("burn", self.burn, "only explosives carry a burn model")
        if self.kind == "bonded" and "bonded" not in self.extra:
            raise InputError("bonded", None, "a bonded-particle rock needs its [bonded] table")

    def _check_explosive(self) -> None:
        if self.burn is None:
            raise InputError("burn", None, "an explosive needs a burn table (D, P_CJ)")
        if getattr(self.eos, "MODEL_ID", None) != EOS_JWL:
            raise InputError(
                "eos.model", getattr(self.eos, "MODEL", None), "an explosive needs a JWL EOS"
            )
        fill = {}
        for eos_key, burn_key in (("D", "D"), ("PCJ", "P_CJ")):
            mine, theirs = getattr(self.eos, eos_key), getattr(self.burn, burn_key)
            if mine is None:
                fill[eos_key] = theirs
            elif abs(mine / theirs - 1.0) > 1e-12:
                raise InputError(
                    f"eos.{eos_key}", mine, f"differs from burn.{burn_key} = {theirs:g}"
                )
        if fill:
            object.__setattr__(self, "eos", dataclasses.replace(self.eos, **fill))
        self.burn.one_minus_v_cj(self.density)

    @property
    def bonded(self):
        """Bonded-particle micro-parameters (kind "bonded"), else None."""
        return self.extra.get("bonded")

    def flatten(self):
        """(eos_id, eos_par, strength_id, strength_par, failure_id, failure_par) for solvers."""
        return (
            *flat_row(self.eos, N_EOS_PAR, EOS_NONE),
            *flat_row(self.strength, N_STRENGTH_PAR, STRENGTH_NONE),
            *flat_row(self.failure, N_FAILURE_PAR, FAILURE_NONE),
        )
