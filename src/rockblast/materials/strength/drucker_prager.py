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

import numpy as np

from rockblast.errors import InputError
from rockblast.materials.layout import STRENGTH_DRUCKER_PRAGER
from rockblast.materials.registry import register_strength
from rockblast.materials.strength.elastic import padded
from rockblast.materials.validation import NONNEGATIVE, POSITIVE, check_range, validate_fields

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


@register_strength
@dataclass(frozen=True)
class DruckerPrager:
    """G (Pa), friction angle (deg), cohesion c (Pa), tension cutoff (Pa, ≥ 0), match."""

    shear_modulus: float
    friction_angle_deg: float
    cohesion: float
    tension_cutoff: float | None = None
    match: str = "plane_strain"

    MODEL: ClassVar[str] = "drucker_prager"
    MODEL_ID: ClassVar[int] = STRENGTH_DRUCKER_PRAGER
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
    def t_cut(self) -> float:
        """Largest mean tension carried (Pa): the given cutoff, capped at the cone apex."""
        alpha, k = self.alpha_k
        apex = k / (3.0 * alpha) if alpha > 0.0 else math.inf
        return apex if self.tension_cutoff is None else min(self.tension_cutoff, apex)

    def to_array(self) -> np.ndarray:
        alpha, k = self.alpha_k
        t = self.t_cut
        return padded([self.shear_modulus, alpha, k, t if math.isfinite(t) else 1e300])
