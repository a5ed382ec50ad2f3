"""Johnson–Holmquist 2 (JH-2) brittle-material model: the simpler comparison model to RHT.

Johnson & Holmquist (1994), "An improved computational constitutive model for brittle
materials", AIP Conf. Proc. 309, 981; LS-DYNA *MAT_JOHNSON_HOLMQUIST_CERAMICS (MAT_110;
card MID RO G A B C M N / EPSI T SFMAX HEL PHEL BETA / D1 D2 K1 K2 K3 FS, recalled, not
checked against the manual; EFMIN, the failure-strain floor, is a rockblast addition
with default 0). Normalised
σ* = q/σ_HEL, P* = p/P_HEL, T* = T/P_HEL, σ_HEL = 1.5(HEL − P_HEL) (uniaxial strain):

- intact    σ*_i = A (P* + T*)^N (1 + C ln ε̇*), zero for P* ≤ −T*;
- fractured σ*_f = min(B P*^M (1 + C ln ε̇*), SFMAX), zero for P* ≤ 0;
- current   σ* = σ*_i − D(σ*_i − σ*_f), D = Σ Δε_p/ε_f, ε_f = max(EFMIN, D1 (P* + T*)^D2);
- ε̇* = ε̇/EPSI, the rate term taken as 1 for ε̇* < 1; pressure from the polynomial
  K1 μ + K2 μ² + K3 μ³ (K1 μ in tension), never below −T(1 − D).

Against RHT it has no Lode-angle dependence, no hardening (elastic–perfectly plastic until
damage), one power law for all pressures and a logarithmic rate law. Bulking (BETA) is not
implemented: only BETA = 0 is accepted. :meth:`JH2Params.from_rht` derives a JH-2 set from
an RHT set of the same rock (docs/rht.md) so that the two can be compared in one blast.

Return mapping: with ε_f fixed over the step the current strength is linear in the plastic
increment, so the consistency condition at fixed p is solved in closed form (exact for any
step size); the same J2 radial return as RHT (rht_update.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numba import njit

from rockblast.errors import InputError
from rockblast.materials.registry import ModelUnit, StrengthRow
from rockblast.materials.tensors import equivalent_stress, rotate_and_trial, trial_deviator_np
from rockblast.materials.validation import ANY, NONNEGATIVE, POSITIVE, validate_fields

ID = 5
NAME = "jh2"

(
    JH2_G,
    JH2_A,
    JH2_N,
    JH2_B,
    JH2_M,
    JH2_C,
    JH2_EPSI,
    JH2_T,
    JH2_SFMAX,
    JH2_SHEL,
    JH2_PHEL,
    JH2_D1,
    JH2_D2,
    JH2_EFMIN,
) = range(14)
NSV_JH2 = 0

ALIASES = {
    "RO": "density",
    "G": "shear_modulus",
    "A": "a",
    "B": "b",
    "C": "c",
    "M": "m",
    "N": "n",
    "EPSI": "eps0",
    "T": "tensile_strength",
    "SFMAX": "sfmax",
    "HEL": "hel",
    "PHEL": "p_hel",
    "BETA": "beta",
    "D1": "d1",
    "D2": "d2",
    "K1": "k1",
    "K2": "k2",
    "K3": "k3",
    "FS": "erosion_strain",
    "EFMIN": "eps_f_min",
}


@dataclass(frozen=True)
class JH2Params(StrengthRow):
    """JH-2 parameters in SI (LS-DYNA names accepted as aliases, see ``ALIASES``)."""

    density: float
    shear_modulus: float
    a: float
    n: float
    tensile_strength: float
    hel: float
    p_hel: float
    k1: float
    b: float = 0.0
    m: float = 1.0
    c: float = 0.0
    eps0: float = 1.0
    sfmax: float = 1e20
    d1: float = 0.0
    d2: float = 1.0
    eps_f_min: float = 0.0
    k2: float = 0.0
    k3: float = 0.0
    beta: float = 0.0
    erosion_strain: float = 2.0

    MODEL: ClassVar[str] = NAME
    MODEL_ID: ClassVar[int] = ID
    # the row layout, indices JH2_* above
    PARAMS: ClassVar[tuple[str, ...]] = (
        "shear_modulus",
        "a",
        "n",
        "b",
        "m",
        "c",
        "eps0",
        "tensile_strength",
        "sfmax",
        "sigma_hel",
        "p_hel",
        "d1",
        "d2",
        "eps_f_min",
    )
    NSV: ClassVar[int] = NSV_JH2
    ALIASES: ClassVar[dict[str, str]] = ALIASES
    UNITS: ClassVar[dict[str, str]] = {
        "density": "density",
        "eps0": "rate",
        **{
            k: "pressure"
            for k in ("shear_modulus", "tensile_strength", "hel", "p_hel", "k1", "k2", "k3")
        },
    }

    def __post_init__(self):
        validate_fields(
            self,
            {
                **{
                    k: POSITIVE
                    for k in (
                        "density",
                        "shear_modulus",
                        "a",
                        "n",
                        "hel",
                        "p_hel",
                        "k1",
                        "eps0",
                        "sfmax",
                        "erosion_strain",
                    )
                },
                **{
                    k: NONNEGATIVE
                    for k in ("tensile_strength", "b", "m", "c", "d1", "d2", "eps_f_min")
                },
                **{k: ANY for k in ("k2", "k3", "beta")},
            },
        )
        if self.beta != 0.0:
            raise InputError("beta", self.beta, "bulking is not implemented; use BETA = 0")
        if self.hel <= self.p_hel:
            raise InputError("hel", self.hel, "HEL must exceed PHEL (σ_HEL = 1.5(HEL − PHEL))")
        if self.d1 == 0.0 and self.eps_f_min == 0.0:
            raise InputError("d1", self.d1, "give D1 > 0 or EFMIN > 0 (failure strain)")

    @property
    def sigma_hel(self) -> float:
        return 1.5 * (self.hel - self.p_hel)

    @classmethod
    def from_lsdyna(cls, **cards) -> JH2Params:
        return cls(**{ALIASES.get(k.upper(), k): v for k, v in cards.items()})

    @classmethod
    def from_rht(cls, rht, p_max_star: float = 20.0) -> JH2Params:
        """A JH-2 set for the same rock: σ_HEL = P_HEL = fc; the intact curve passes
        exactly through unconfined compression (P* = 1/3, σ* = 1) and uniaxial tension
        (P* = −ft*/3, σ* = ft*), T* fitted (least squares in log) to RHT's compressive
        meridian over 1/3 ≤ p* ≤ ``p_max_star``; fractured B = AF, M = NF; D1, D2, EFMIN
        = D1, D2, EPM; EPSI = E0C and C such that the unconfined strength at 100 1/s is
        RHT's F_c(100) fc (JH-2 scales the whole curve, RHT shifts it along p*, so matching
        the factor itself would overshoot the unconfined strength); K1..K3 = A1..A3."""
        from scipy.optimize import minimize_scalar

        A, N, ft = rht.failure_a, rht.failure_n, rht.ft_star
        pm = np.linspace(1.0 / 3.0, p_max_star, 200)
        y_rht = A * (pm - 1.0 / 3.0 + A ** (-1.0 / N)) ** N

        def shape(t):
            n = math.log(1.0 / ft) / math.log((1.0 / 3.0 + t) / (t - ft / 3.0))
            return n, (1.0 / 3.0 + t) ** (-n)

        def misfit(t):
            n, a = shape(t)
            return float(np.sum(np.log(a * (pm + t) ** n / y_rht) ** 2))

        t = minimize_scalar(
            misfit, bounds=(ft / 3.0 * (1 + 1e-6), 2.0), method="bounded", options={"xatol": 1e-10}
        ).x
        n, a = shape(t)
        # rate: the unconfined strength at 100 1/s is RHT's F_c fc, i.e. σ* = F_c at P* = F_c/3
        f100 = (100.0 / rht.eps0_c) ** rht.beta_c
        rf = f100 / (a * (f100 / 3.0 + t) ** n)
        fc = rht.fc
        return cls(
            density=rht.density,
            shear_modulus=rht.shear_modulus,
            a=a,
            n=n,
            tensile_strength=t * fc,
            hel=fc + 2.0 / 3.0 * fc,
            p_hel=fc,
            k1=rht.a1,
            k2=rht.a2,
            k3=rht.a3,
            b=rht.af,
            m=rht.nf,
            c=(rf - 1.0) / math.log(100.0 / rht.eps0_c),
            eps0=rht.eps0_c,
            d1=rht.d1,
            d2=rht.d2,
            eps_f_min=rht.eps_min,
            erosion_strain=rht.erosion_strain,
        )

    def polynomial_eos(self):
        """The JH-2 polynomial EOS (no energy term, K1 in tension)."""
        from rockblast.materials.eos.polynomial import PolynomialEOS

        return PolynomialEOS(rho0=self.density, A1=self.k1, A2=self.k2, A3=self.k3, T1=self.k1)


@njit(cache=True, error_model="numpy")
def jh2_strengths(par, p, eps_rate):
    """(σ_i, σ_f, ε_f): intact and fractured strengths (Pa) and the failure strain."""
    ps = p / par[JH2_PHEL]
    ts = par[JH2_T] / par[JH2_PHEL]
    rf = 1.0 + par[JH2_C] * math.log(eps_rate / par[JH2_EPSI]) if eps_rate > par[JH2_EPSI] else 1.0
    si = par[JH2_SHEL] * par[JH2_A] * (ps + ts) ** par[JH2_N] * rf if ps + ts > 0.0 else 0.0
    sf = (
        par[JH2_SHEL] * min(par[JH2_B] * ps ** par[JH2_M] * rf, par[JH2_SFMAX]) if ps > 0.0 else 0.0
    )
    ef = max(par[JH2_EFMIN], par[JH2_D1] * max(ps + ts, 0.0) ** par[JH2_D2])
    return si, sf, ef


def jh2_strengths_np(par, p, eps_rate):
    ps, ts = np.asarray(p, float) / par[JH2_PHEL], par[JH2_T] / par[JH2_PHEL]
    rf = np.where(
        eps_rate > par[JH2_EPSI],
        1.0 + par[JH2_C] * np.log(np.maximum(eps_rate, 1e-300) / par[JH2_EPSI]),
        1.0,
    )
    x = np.maximum(ps + ts, 0.0)
    si = np.where(ps + ts > 0.0, par[JH2_SHEL] * par[JH2_A] * x ** par[JH2_N] * rf, 0.0)
    sf = np.where(
        ps > 0.0,
        par[JH2_SHEL]
        * np.minimum(par[JH2_B] * np.maximum(ps, 0.0) ** par[JH2_M] * rf, par[JH2_SFMAX]),
        0.0,
    )
    return si, sf, np.maximum(par[JH2_EFMIN], par[JH2_D1] * x ** par[JH2_D2])


@njit(cache=True, error_model="numpy")
def jh2_tensile_pressure_limit(par, damage):
    """Most negative pressure carried, −T(1 − D) (Pa)."""
    return -par[JH2_T] * (1.0 - damage)


@njit(cache=True, error_model="numpy")
def tension_limit(par, damage, eps_rate):
    """The unit's tension limit: −T(1 − D), rate-independent."""
    return jh2_tensile_pressure_limit(par, damage)


def tension_limit_np(par, damage, eps_rate):
    """Twin of :func:`tension_limit`."""
    return -par[JH2_T] * (1.0 - np.asarray(damage, dtype=float))


@njit(cache=True, error_model="numpy")
def jh2_return(q_tr, G, si, sf, ef, d0):
    """Plastic increment Δλ of the piecewise-linear consistency condition at fixed p."""
    dy = si - sf
    y0 = si - d0 * dy
    kink = (1.0 - d0) * ef
    den = 3.0 * G - dy / ef
    if den > 0.0:
        dl = (q_tr - y0) / den
        if dl <= kink:
            return dl
    return (q_tr - sf) / (3.0 * G)


@njit(cache=True, error_model="numpy")
def jh2_strength_update(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage):
    """JH-2 point update with the strength-dispatcher signature (rht_update.py)."""
    G = par[JH2_G]
    rotate_and_trial(S, rate, spin, dt, G)
    q_tr = equivalent_stress(S)
    si, sf, ef = jh2_strengths(par, p, eps_rate)
    if q_tr <= si - damage * (si - sf):
        return 0.0, 0.0, damage
    dl = jh2_return(q_tr, G, si, sf, ef, damage)
    d = min(1.0, damage + dl / ef)
    q_new = max(0.0, q_tr - 3.0 * G * dl)
    for i in range(6):
        S[i] *= q_new / q_tr
    return q_new * dl / rho, dl, d


def jh2_strength_update_numpy(par, S, p, rate, spin, dt, eps_rate, eps_p, sv, rho, e, damage):
    """Twin (3×3 matrices, brentq on the consistency condition); (S, sv, w, dλ, D)."""
    from scipy.optimize import brentq

    G = par[JH2_G]
    s_v = trial_deviator_np(S, rate, spin, dt, G)
    q_tr = np.sqrt(1.5 * (np.sum(s_v[:3] ** 2) + 2.0 * np.sum(s_v[3:] ** 2)))
    si, sf, ef = (float(x) for x in jh2_strengths_np(par, p, eps_rate))
    y = lambda dl: si - min(1.0, damage + dl / ef) * (si - sf)
    if q_tr <= y(0.0):
        return s_v, sv, 0.0, 0.0, damage
    dl = brentq(
        lambda dl: q_tr - 3.0 * G * dl - y(dl), 0.0, q_tr / (3.0 * G), xtol=1e-300, rtol=1e-15
    )
    q_new = q_tr - 3.0 * G * dl
    return s_v * q_new / q_tr, sv, q_new * dl / rho, dl, min(1.0, damage + dl / ef)


UNIT = ModelUnit(
    "strength",
    JH2Params,
    jh2_strength_update,
    jh2_strength_update_numpy,
    tension_limit_nb=tension_limit,
    tension_limit_np=tension_limit_np,
)
