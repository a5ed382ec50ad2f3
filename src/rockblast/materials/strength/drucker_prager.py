"""Drucker–Prager pressure-dependent strength matched to Mohr–Coulomb.

Yield F = √J2 + α I1 − k ≤ 0 with I1 = −3p (tension positive), i.e. √J2 ≤ k + 3αp.
Matching to Mohr–Coulomb (φ, c) (Chen & Mizuno 1990, Nonlinear Analysis
in Soil Mechanics):

* outer cone (compression meridian): α = 2 sinφ/(√3(3 − sinφ)), k = 6c cosφ/(√3(3 − sinφ));
* plane strain:                     α = tanφ/√(9 + 12 tan²φ),  k = 3c/√(9 + 12 tan²φ).

The pressure is the EOS's, so the return is radial in the deviatoric plane at fixed p
(zero dilatancy), exact for any step size. A tension cutoff ``tension_cutoff`` limits
the mean tension: p ≥ −t_cut (default: the cone apex, p = −k/(3α)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from numba import njit

from rockblast.errors import InputError
from rockblast.materials.registry import ModelUnit, StrengthRow
from rockblast.materials.strength.elastic import rotate_and_predict
from rockblast.materials.tensors import radial_return, radial_return_np, trial_deviator_np
from rockblast.materials.validation import NONNEGATIVE, POSITIVE, check_range, validate_fields

ID = 3
NAME = "drucker_prager"
MATCHES = ("plane_strain", "outer_cone")


def dp_outer_cone(phi_deg: float, c: float) -> tuple[float, float]:
    """(α, k) of the cone through Mohr–Coulomb's compression meridian."""
    s = math.sin(math.radians(phi_deg))
    d = math.sqrt(3.0) * (3.0 - s)
    return 2.0 * s / d, 6.0 * c * math.cos(math.radians(phi_deg)) / d


def dp_plane_strain(phi_deg: float, c: float) -> tuple[float, float]:
    """(α, k) matching Mohr–Coulomb's collapse load in plane strain."""
    t = math.tan(math.radians(phi_deg))
    d = math.sqrt(9.0 + 12.0 * t * t)
    return t / d, 3.0 * c / d


@njit(cache=True, error_model="numpy")
def update_nb(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage):
    """Elastic trial, then the radial return to √J2 = (1 − D)k + 3αp at the EOS p."""
    G = rotate_and_predict(par, S, rate, spin, dt, damage)
    w, dep = radial_return(S, G, (1.0 - damage) * par[2] + 3.0 * par[1] * p, rho)
    return w, dep, damage


def update_np(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage):
    """Twin of :func:`update_nb` (3×3 matrices); (S_new, sv, w, Δε_p, D)."""
    G = par[0] * (1.0 - damage)
    s = trial_deviator_np(S, rate, spin, dt, G)
    s, w, dep = radial_return_np(s, G, (1.0 - damage) * par[2] + 3.0 * par[1] * p, rho)
    return s, sv, w, dep, damage


def tension_floor(row) -> float:
    """The material table's pressure floor: p ≥ −t_cut (slot 3 of the row)."""
    return -float(row[3])


@dataclass(frozen=True)
class DruckerPrager(StrengthRow):
    """G (Pa), friction angle (deg), cohesion c (Pa), tension cutoff (Pa, ≥ 0), match."""

    shear_modulus: float
    friction_angle_deg: float
    cohesion: float
    tension_cutoff: float | None = None
    match: str = "plane_strain"

    MODEL: ClassVar[str] = NAME
    MODEL_ID: ClassVar[int] = ID
    PARAMS: ClassVar[tuple[str, ...]] = ("shear_modulus", "alpha", "k", "t_cut")
    NSV: ClassVar[int] = 0
    ALIASES: ClassVar[dict[str, str]] = {
        "G": "shear_modulus",
        "SHEAR": "shear_modulus",
        "phi": "friction_angle_deg",
        "c": "cohesion",
    }
    UNITS: ClassVar[dict[str, str]] = {
        "shear_modulus": "pressure",
        "cohesion": "pressure",
        "tension_cutoff": "pressure",
        "friction_angle_deg": "angle",
    }

    def __post_init__(self):
        validate_fields(
            self,
            {
                "shear_modulus": POSITIVE,
                "cohesion": NONNEGATIVE,
                "friction_angle_deg": (0.0, 90.0, True, False),
            },
        )
        if self.match not in MATCHES:
            raise InputError("match", self.match, f"must be one of {', '.join(MATCHES)}")
        if self.friction_angle_deg == 0.0 and self.cohesion == 0.0:
            raise InputError("cohesion", self.cohesion, "φ = 0 and c = 0 leave no strength")
        if self.tension_cutoff is not None:
            t = check_range("tension_cutoff", self.tension_cutoff, NONNEGATIVE)
            object.__setattr__(self, "tension_cutoff", t)

    @property
    def alpha_k(self) -> tuple[float, float]:
        fn = dp_plane_strain if self.match == "plane_strain" else dp_outer_cone
        return fn(self.friction_angle_deg, self.cohesion)

    @property
    def alpha(self) -> float:
        return self.alpha_k[0]

    @property
    def k(self) -> float:
        return self.alpha_k[1]

    @property
    def t_cut(self) -> float:
        """Largest mean tension carried (Pa): the given cutoff, capped at the cone apex."""
        alpha, k = self.alpha_k
        apex = k / (3.0 * alpha) if alpha > 0.0 else math.inf
        return apex if self.tension_cutoff is None else min(self.tension_cutoff, apex)


UNIT = ModelUnit("strength", DruckerPrager, update_nb, update_np, pressure_floor=tension_floor)
