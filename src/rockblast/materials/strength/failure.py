"""Tensile failure with damage, so that cracks open in SPH.

While the largest principal stress is at or above the current (softened) tensile
strength (1 − D)σ_t, damage grows with the largest principal strain increment,
ΔD = max(0, Δε_1)/ε_crack, D ≤ 1 — a linear-softening crack band
(Hillerborg et al. 1976 cohesive-crack idea; ε_crack is the crack-opening strain over
which tension falls to zero). Damaged particles carry (1 − D) of the deviatoric stress
and of any tension (negative pressure), and nothing in tension at D = 1
(Benz & Asphaug 1995 use the same (1 − D) scaling).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from rockblast.materials.registry import FailureRow, ModelUnit
from rockblast.materials.tensors import max_principal, voigt_to_matrix
from rockblast.materials.validation import POSITIVE, validate_fields

ID = 1
NAME = "tensile"


@njit(cache=True, inline="always", error_model="numpy")
def update_nb(fpar, S, p, rate, dt, damage):
    """New damage after an increment dt; S is rescaled to the new (1 − D).

    The largest principal stress of σ = S − pI is max_principal(S) − p.
    """
    if damage >= 1.0:
        return damage
    keep = 1.0 - damage
    if max_principal(S) - p < keep * fpar[0]:
        return damage
    d_new = min(1.0, damage + max(0.0, max_principal(rate) * dt) / fpar[1])
    f = (1.0 - d_new) / keep
    for i in range(6):
        S[i] *= f
    return d_new


def update_np(fpar, S, p, rate, dt, damage):
    """Twin of :func:`update_nb` (numpy.linalg.eigvalsh); returns (S_new, damage)."""
    S = np.array(S, dtype=float)
    if damage >= 1.0:
        return S, damage
    s1 = np.linalg.eigvalsh(voigt_to_matrix(S) - p * np.eye(3)).max()
    e1 = np.linalg.eigvalsh(voigt_to_matrix(rate) * dt).max()
    if s1 < (1 - damage) * fpar[0]:
        return S, damage
    d_new = min(1.0, damage + max(0.0, e1) / fpar[1])
    return S * (1.0 - d_new) / (1.0 - damage), d_new


@dataclass(frozen=True)
class TensileFailure(FailureRow):
    """``tensile_strength`` σ_t (Pa) and ``crack_strain`` ε_crack (–)."""

    tensile_strength: float
    crack_strain: float = 1e-3

    MODEL: ClassVar[str] = NAME
    MODEL_ID: ClassVar[int] = ID
    PARAMS: ClassVar[tuple[str, ...]] = ("tensile_strength", "crack_strain")
    ALIASES: ClassVar[dict[str, str]] = {"sigma_t": "tensile_strength", "eps_crack": "crack_strain"}
    UNITS: ClassVar[dict[str, str]] = {
        "tensile_strength": "pressure",
        "crack_strain": "dimensionless",
    }

    def __post_init__(self):
        validate_fields(self, {"tensile_strength": POSITIVE, "crack_strain": POSITIVE})


UNIT = ModelUnit("failure", TensileFailure, update_nb, update_np)
