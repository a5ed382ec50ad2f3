"""Parameters of the RHT rock/concrete model (as in LS-DYNA *MAT_RHT), and their layout.

Riedel, Thoma, Hiermaier & Schmolinske (1999), "Penetration of reinforced concrete by
BETA-B-500", 9th ISIEMS; Riedel (2000) PhD thesis; LS-DYNA Keyword Manual vol. II,
*MAT_RHT (card order: MID RO SHEAR ONEMPA EPSF B0 B1 T1 / A N FC FS* FT* Q0 B T2 /
E0C E0T EC ET BETAC BETAT PTF / GC* GT* XI D1 D2 EPM AF NF / GAMMA A1 A2 A3 PEL PCO NP
ALPHA). Parameters are SI; every LS-DYNA name is accepted as an alias (``ALIASES``).

Defaults where a card leaves a value blank:
- LS-DYNA (*MAT_RHT, Keyword User's Manual vol. II): EPSF = 2.0, PTF = 0.001, ONEMPA = 0
  (-> 1 MPa in the card's pressure unit; in SI the factor is 1e6 Pa and is implied, so
  it is not stored).
- Derived: BETAC = 4/(20 + 3 fc), BETAT = 2/(20 + fc) with fc in MPa (Riedel's rate
  exponents, Riedel 2000); T1 = A1 (Kratos RHT law and every case set here).
- Assumed (not verified against LS-DYNA's own defaults): PEL = 2fc/3 (the ratio in the
  Kalatongke set and Autodyn's CONC-35MPa), and the C30/37 concrete values of Riedel (2000)
  / the LS-DYNA card for the dimensionless ones (A 1.6, N 0.61, FS* 0.18, FT* 0.10,
  Q0 0.6805, B 0.0105, GC* 0.53, GT* 0.7, XI 0.5, D1 0.04, D2 1.0, EPM 0.01, AF 1.6, NF 0.61, NP 3),
  PCO 6 GPa, ALPHA 1 (non-porous), reference rates 3e-5/3e-6 1/s, break rates 3e25 1/s.
ONEMPA < 0 (LS-DYNA's automatic generation from fc) is refused: give the parameters.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from rockblast.errors import InputError
from rockblast.materials.registry import StrengthRow
from rockblast.materials.validation import (
    ANY,
    FRACTION,
    NONNEGATIVE,
    OPEN_FRACTION,
    POSITIVE,
    validate_fields,
)

ID = 4
NAME = "rht"

# --- index layout of RHTParams.to_array() (for the compiled RHT model) --------------
(
    RHT_FC,
    RHT_FS,
    RHT_FT,
    RHT_A,
    RHT_N,
    RHT_Q0,
    RHT_B,
    RHT_G,
    RHT_GC,
    RHT_GT,
    RHT_XI,
    RHT_D1,
    RHT_D2,
    RHT_EPM,
    RHT_AF,
    RHT_NF,
    RHT_E0C,
    RHT_E0T,
    RHT_EC,
    RHT_ET,
    RHT_BETAC,
    RHT_BETAT,
    RHT_PTF,
    RHT_EPSF,
    RHT_A1,
    RHT_A2,
    RHT_A3,
    RHT_B0,
    RHT_B1,
    RHT_T1,
    RHT_T2,
    RHT_PEL,
    RHT_PCO,
    RHT_NP,
    RHT_ALPHA0,
    RHT_RHO0,
    RHT_GAMMA,
    RHT_GAMMA_C,
    RHT_GAMMA_T,
) = range(39)
N_RHT_PAR = 39  # RHT_GAMMA_C/T: γ of the cube-root rate regime, F = γ ε̇^(1/3) above EC/ET
# the attribute stored in each slot, in the order of the RHT_* indices
ROW_NAMES = (
    "fc",
    "fs_star",
    "ft_star",
    "failure_a",
    "failure_n",
    "q0",
    "b_lode",
    "shear_modulus",
    "gc_star",
    "gt_star",
    "xi",
    "d1",
    "d2",
    "eps_min",
    "af",
    "nf",
    "eps0_c",
    "eps0_t",
    "eps_c_break",
    "eps_t_break",
    "beta_c",
    "beta_t",
    "ptf",
    "erosion_strain",
    "a1",
    "a2",
    "a3",
    "b0",
    "b1",
    "t1",
    "t2",
    "p_el",
    "p_co",
    "n_p",
    "alpha0",
    "density",
    "gamma",
    "rate_gamma_c",
    "rate_gamma_t",
)

ALIASES = {
    "RO": "density",
    "SHEAR": "shear_modulus",
    "ONEMPA": "onempa",
    "EPSF": "erosion_strain",
    "B0": "b0",
    "B1": "b1",
    "T1": "t1",
    "A": "failure_a",
    "N": "failure_n",
    "FC": "fc",
    "FS*": "fs_star",
    "FT*": "ft_star",
    "Q0": "q0",
    "B": "b_lode",
    "T2": "t2",
    "E0C": "eps0_c",
    "E0T": "eps0_t",
    "EC": "eps_c_break",
    "ET": "eps_t_break",
    "BETAC": "beta_c",
    "BETAT": "beta_t",
    "PTF": "ptf",
    "GC*": "gc_star",
    "GT*": "gt_star",
    "XI": "xi",
    "D1": "d1",
    "D2": "d2",
    "EPM": "eps_min",
    "AF": "af",
    "NF": "nf",
    "GAMMA": "gamma",
    "A1": "a1",
    "A2": "a2",
    "A3": "a3",
    "PEL": "p_el",
    "PCO": "p_co",
    "NP": "n_p",
    "ALPHA": "alpha0",
}
_PRESSURE = ("shear_modulus", "fc", "t1", "t2", "a1", "a2", "a3", "p_el", "p_co")
_RATE = ("eps0_c", "eps0_t", "eps_c_break", "eps_t_break")


@dataclass(frozen=True)
class RHTParams(StrengthRow):
    """RHT parameter set in SI (see the module docstring for names and defaults)."""

    density: float
    shear_modulus: float
    fc: float
    a1: float
    a2: float = 0.0
    a3: float = 0.0
    b0: float = 0.0
    b1: float = 0.0
    t1: float | None = None
    t2: float = 0.0
    failure_a: float = 1.6
    failure_n: float = 0.61
    fs_star: float = 0.18
    ft_star: float = 0.10
    q0: float = 0.6805
    b_lode: float = 0.0105
    eps0_c: float = 3.0e-5
    eps0_t: float = 3.0e-6
    eps_c_break: float = 3.0e25
    eps_t_break: float = 3.0e25
    beta_c: float | None = None
    beta_t: float | None = None
    ptf: float = 0.001
    gc_star: float = 0.53
    gt_star: float = 0.7
    xi: float = 0.5
    d1: float = 0.04
    d2: float = 1.0
    eps_min: float = 0.01
    af: float = 1.6
    nf: float = 0.61
    gamma: float = 0.0
    p_el: float | None = None
    p_co: float = 6.0e9
    n_p: float = 3.0
    alpha0: float = 1.0
    erosion_strain: float = 2.0
    onempa: float | None = None

    NSV: ClassVar[int] = 3  # internal variables per particle (rht.NSV_RHT)
    MODEL: ClassVar[str] = NAME
    MODEL_ID: ClassVar[int] = ID
    PARAMS: ClassVar[tuple[str, ...]] = ROW_NAMES
    ALIASES: ClassVar[dict[str, str]] = ALIASES
    UNITS: ClassVar[dict[str, str]] = {
        "density": "density",
        **{k: "pressure" for k in _PRESSURE},
        **{k: "rate" for k in _RATE},
    }

    def __post_init__(self):
        if self.onempa is not None and self.onempa not in (0.0, 1.0e6):
            raise InputError(
                "onempa",
                self.onempa,
                "in SI the only ONEMPA is 1e6 (or 0); negative values ask "
                "LS-DYNA to generate parameters, which rockblast does not do",
            )
        object.__setattr__(self, "onempa", None)
        fc_mpa = float(self.fc) / 1e6 if isinstance(self.fc, int | float) else self.fc
        derived = {"t1": self.a1, "beta_c": None, "beta_t": None, "p_el": None}
        if isinstance(fc_mpa, float) and fc_mpa > 0:
            derived.update(
                beta_c=4.0 / (20.0 + 3.0 * fc_mpa),
                beta_t=2.0 / (20.0 + fc_mpa),
                p_el=2.0 * self.fc / 3.0,
            )
        for name, value in derived.items():
            if getattr(self, name) is None:
                object.__setattr__(self, name, value)
        rules = {
            k: POSITIVE
            for k in (
                "density",
                "shear_modulus",
                "fc",
                "a1",
                "t1",
                "failure_a",
                "failure_n",
                "d1",
                "nf",
                "n_p",
                "erosion_strain",
                "p_el",
                "p_co",
                *_RATE,
            )
        }
        rules.update({k: ANY for k in ("a2", "a3", "b0", "b1", "t2", "gamma")})
        rules.update(
            {k: NONNEGATIVE for k in ("b_lode", "beta_c", "beta_t", "xi", "d2", "eps_min", "af")}
        )
        rules.update({k: OPEN_FRACTION for k in ("fs_star", "ft_star", "q0", "gc_star", "gt_star")})
        rules.update(ptf=FRACTION, alpha0=(1.0, None, True, True))
        validate_fields(self, rules)
        if self.eps_c_break < self.eps0_c or self.eps_t_break < self.eps0_t:
            raise InputError(
                "eps_c_break",
                self.eps_c_break,
                "break strain rates must not be below the reference rates",
            )
        if self.alpha0 > 1.0 and self.p_co <= self.p_el:
            raise InputError("p_co", self.p_co, "compaction pressure must exceed PEL")

    @classmethod
    def from_lsdyna(cls, **cards) -> RHTParams:
        """Build from LS-DYNA names (RO, SHEAR, FC, FS*, ...) given in SI."""
        kw = {}
        for key, value in cards.items():
            name = ALIASES.get(key.upper(), key)
            if name in kw:
                raise InputError(key, value, f"given twice (as {name})")
            kw[name] = value
        return cls(**kw)

    def rate_gammas(self) -> tuple[float, float]:
        """γ_c, γ_t making (ε̇/ε̇0)^β = γ ε̇^(1/3) continuous at the break rates."""
        gc = (self.eps_c_break / self.eps0_c) ** self.beta_c / self.eps_c_break ** (1 / 3)
        gt = (self.eps_t_break / self.eps0_t) ** self.beta_t / self.eps_t_break ** (1 / 3)
        return gc, gt

    def polynomial_eos(self):
        """The solid-matrix polynomial EOS of this set (p–α porosity left to the model)."""
        from rockblast.materials.eos.polynomial import PolynomialEOS

        return PolynomialEOS(
            rho0=self.density,
            A1=self.a1,
            A2=self.a2,
            A3=self.a3,
            B0=self.b0,
            B1=self.b1,
            T1=self.t1,
            T2=self.t2,
        )

    @property
    def rate_gamma_c(self) -> float:
        return self.rate_gammas()[0]

    @property
    def rate_gamma_t(self) -> float:
        return self.rate_gammas()[1]
