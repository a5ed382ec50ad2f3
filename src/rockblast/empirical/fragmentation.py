"""Fragment size distributions: Kuz-Ram (Cunningham) and Swebrec (Ouchterlony).

Sizes in metres in the API (the Kuz-Ram formula itself is in cm and is converted).
Sources: Cunningham, "The Kuz-Ram model for prediction of fragmentation from blasting",
1st Int. Symp. Rock Fragmentation by Blasting, Luleå 1983; Cunningham, "Fragmentation
estimations and the Kuz-Ram model – four years on", 2nd Symp., Keystone 1987; Cunningham,
"The Kuz-Ram fragmentation model – 20 years on", Brighton Conf. Proc., EFEE 2005;
Ouchterlony, "The Swebrec function: linking fragmentation by blasting and crushing",
Mining Technology (Trans. IMM A) 114 (2005) A29–A44.
"""

from __future__ import annotations

import math

import numpy as np

from rockblast.errors import InputError

LN2 = math.log(2.0)

#: Rock-mass description (Cunningham 1987): powdery/friable 10, massive 50; vertically
#: jointed rock takes the joint factor JF instead.
RMD = {"powdery": 10.0, "friable": 10.0, "massive": 50.0}


def _positive(name, value):
    v = np.asarray(value, dtype=float)
    if np.any(~np.isfinite(v)) or np.any(v <= 0):
        raise InputError(name, value, "must be a positive number")
    return v


def rock_density_influence(density):
    """RDI = 25 ρ − 50, ρ in t/m³ (argument in kg/m³) (Cunningham 1987)."""
    return 25.0 * np.asarray(density, float) / 1000.0 - 50.0


def hardness_factor(youngs_modulus=None, ucs=None):
    """HF = E/3 for E < 50 GPa, else UCS/5 (E in GPa, UCS in MPa; arguments in Pa)
    (Cunningham 1987)."""
    if youngs_modulus is not None and youngs_modulus < 50e9:
        return youngs_modulus / 1e9 / 3.0
    if ucs is None:
        raise InputError("ucs", ucs, "needed for the hardness factor when E >= 50 GPa")
    return ucs / 1e6 / 5.0


def rock_factor(rmd, jf, rdi, hf):
    """A = 0.06 (RMD + JF + RDI + HF) (Cunningham 1987)."""
    return 0.06 * (rmd + jf + rdi + hf)


def kuz_ram_x50(
    rock_factor_a,
    powder_factor,
    charge_mass,
    rws=100.0,
    version="1987",
    timing_factor=1.0,
    correction=1.0,
):
    """Median fragment size x50 (m).

    1983/87: x50 = A K^−0.8 Q^(1/6) (115/RWS)^(19/30) (cm); 2005: x50 = A A_T K^−0.8 Q^(1/6)
    (115/RWS)^(19/20) C(A), A_T the timing factor and C(A) the site correction, both given
    by the user here. K powder factor (kg/m³), Q charge per hole (kg), RWS weight strength
    relative to ANFO = 100.
    """
    a = _positive("rock_factor", rock_factor_a)
    k = _positive("powder_factor", powder_factor)
    q = _positive("charge_mass", charge_mass)
    s = _positive("rws", rws)
    if version in ("1983", "1987"):
        x_cm = a * k**-0.8 * q ** (1 / 6) * (115.0 / s) ** (19 / 30)
    elif version == "2005":
        x_cm = a * timing_factor * k**-0.8 * q ** (1 / 6) * (115.0 / s) ** (19 / 20) * correction
    else:
        raise InputError("version", version, "use '1983', '1987' or '2005'")
    return x_cm / 100.0


def uniformity_index(
    burden,
    spacing,
    hole_diameter,
    drill_deviation,
    charge_length,
    bench_height,
    bottom_charge=None,
    column_charge=None,
    staggered=False,
):
    """Rosin–Rammler uniformity n (Cunningham 1987/2005):
    n = (2.2 − 14B/d) √((1 + S/B)/2) (1 − W/B) (|BCL − CCL|/L + 0.1)^0.1 (L/H), ×1.1 if
    staggered. B, S, W, L, H in m; d enters in mm (the argument is in m). The
    bottom/column-charge term applies to two-charge columns; it is 1 when they are not given.
    """
    b = _positive("burden", burden)
    d_mm = _positive("hole_diameter", hole_diameter) * 1000.0
    n = (2.2 - 14.0 * b / d_mm) * np.sqrt((1 + spacing / b) / 2) * (1 - drill_deviation / b)
    if bottom_charge is not None and column_charge is not None:
        n = n * (abs(bottom_charge - column_charge) / charge_length + 0.1) ** 0.1
    n = n * charge_length / bench_height
    return n * 1.1 if staggered else n


def rosin_rammler_retained(x, x50, n):
    """Mass fraction retained R(x) = exp(−ln2 (x/x50)^n) (Cunningham 1983; 0.693 = ln 2)."""
    return np.exp(-LN2 * (np.asarray(x, float) / x50) ** n)


def rosin_rammler_passing(x, x50, n):
    """Mass fraction passing P(x) = 1 − R(x)."""
    return -np.expm1(-LN2 * (np.asarray(x, float) / x50) ** n)


def rosin_rammler_size(passing, x50, n):
    """Size x at a passing fraction P: x = x50 (ln(1/(1 − P))/ln 2)^(1/n)."""
    p = np.asarray(passing, float)
    return x50 * (-np.log1p(-p) / LN2) ** (1.0 / n)


def swebrec_b(x50, xmax, n):
    """Swebrec curve-shape b = 2 ln2 ln(x_max/x50) n, matching the Kuz-Ram slope at x50
    (Ouchterlony 2005)."""
    return 2.0 * LN2 * math.log(xmax / x50) * n


def swebrec_passing(x, x50, xmax, b):
    """P(x) = 1/(1 + [ln(x_max/x)/ln(x_max/x50)]^b) for 0 < x < x_max, 1 above
    (Ouchterlony 2005)."""
    x = np.asarray(x, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.log(xmax / x) / math.log(xmax / x50)
        p = 1.0 / (1.0 + np.where(f > 0, f, 0.0) ** b)
    return np.where(x >= xmax, 1.0, np.where(x <= 0, 0.0, p))


def swebrec_size(passing, x50, xmax, b):
    """Inverse of :func:`swebrec_passing`: x = x_max (x50/x_max)^f, f = (1/P − 1)^(1/b)."""
    p = np.asarray(passing, float)
    f = (1.0 / p - 1.0) ** (1.0 / b)
    return xmax * (x50 / xmax) ** f


def kuz_ram_prediction(
    burden,
    spacing,
    hole_diameter,
    charge_length,
    bench_height,
    charge_mass,
    powder_factor,
    rock_density,
    ucs,
    youngs_modulus=None,
    rws=100.0,
    rmd=RMD["massive"],
    jf=0.0,
    drill_deviation=0.0,
):
    """Kuz-Ram (Cunningham 1987) fragmentation of a bench design, and its Swebrec link.

    A = 0.06 (RMD + JF + RDI + HF) (:func:`rock_factor`), x50 = :func:`kuz_ram_x50`,
    n = :func:`uniformity_index`; Swebrec with x_max = min(S, B) (Ouchterlony 2005, the
    largest block when the in-situ block size is unknown) and b = :func:`swebrec_b`.
    Returns x50, n, xmax, b, P20/P50/P80 of the Rosin–Rammler curve (m) and A."""
    a = rock_factor(
        rmd, jf, rock_density_influence(rock_density), hardness_factor(youngs_modulus, ucs)
    )
    x50 = float(kuz_ram_x50(a, powder_factor, charge_mass, rws))
    n = float(
        uniformity_index(
            burden, spacing, hole_diameter, drill_deviation, charge_length, bench_height
        )
    )
    xmax = float(min(spacing, burden))
    out = {"x50": x50, "n": n, "rock_factor": float(a)}
    for q in (0.2, 0.5, 0.8):
        out[f"p{round(100 * q)}_m"] = float(rosin_rammler_size(q, x50, n))
    if xmax > x50:
        out["xmax"] = xmax
        out["b"] = float(swebrec_b(x50, xmax, n))
    return out
