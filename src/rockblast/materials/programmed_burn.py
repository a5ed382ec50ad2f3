"""Programmed burn: lighting times and burn fraction (LS-DYNA / OpenRadioss mat005 form).

Lighting time of a point x (LS-DYNA *MAT_HIGH_EXPLOSIVE_BURN, Theory Manual): the
earliest arrival of a detonation front running at the VOD D from every primer i lit at
its delay t_i,

    t_l(x) = min_i (|x − x_i|/D + t_i),

optionally only over the primers of the point's own charge (multi-hole blasts, where
one hole's front must not light another hole through the rock).

Burn fraction (LS-DYNA *MAT_HIGH_EXPLOSIVE_BURN, OpenRadioss law 5):
F = min(1, max(F1, F2)), held at 1 once reached, with F1 = 2(t − t_l)D/(3Δx) for
t > t_l (0 before), F2 = (1 − V)/(1 − V_CJ), 1 − V_CJ = P_CJ/(ρ0 D²), V = ρ0/ρ.
BETA = 0 uses both, 1 only F2, 2 only F1. The products pressure is F·p_JWL.
"""

from __future__ import annotations

import numpy as np
from numba import njit


def lighting_times(x, primers, delays, D: float, group=None, primer_group=None):
    """t_l (s) per point: x (N, dim), primers (P, dim) m, delays (P,) s, VOD D (m/s).

    ``group`` (N,) and ``primer_group`` (P,) restrict each point to the primers of its
    own charge; points with no primer of their group get +inf (never lit).
    """
    x = np.atleast_2d(np.asarray(x, dtype=np.float64))
    primers = np.asarray(primers, dtype=np.float64).reshape(-1, x.shape[1])
    delays = np.broadcast_to(np.asarray(delays, dtype=np.float64), (primers.shape[0],))
    t = np.full(x.shape[0], np.inf)
    for i in range(primers.shape[0]):
        ti = np.sqrt(((x - primers[i]) ** 2).sum(axis=1)) / D + delays[i]
        if group is not None and primer_group is not None:
            ti = np.where(np.asarray(group) == primer_group[i], ti, np.inf)
        t = np.minimum(t, ti)
    return t


@njit(cache=True, inline="always", error_model="numpy")
def burn_fraction(t, t_light, dx, D, rel_volume, one_minus_vcj, beta, f_old):
    """Burn fraction F at time t (see the module docstring); ``f_old`` ≥ 1 stays 1."""
    if f_old >= 1.0:
        return 1.0
    f1 = 0.0
    if t > t_light:
        f1 = 2.0 * (t - t_light) * D / (3.0 * dx)
    f2 = (1.0 - rel_volume) / one_minus_vcj
    if beta == 1:
        f = f2
    elif beta == 2:
        f = f1
    else:
        f = max(f1, f2)
    return min(1.0, max(f, 0.0))


def burn_fraction_numpy(t, t_light, dx, D, rel_volume, one_minus_vcj, beta, f_old):
    """Vectorised twin of :func:`burn_fraction`."""
    t_light, dx, rel_volume, f_old = np.broadcast_arrays(
        *(np.asarray(a, dtype=np.float64) for a in (t_light, dx, rel_volume, f_old))
    )
    with np.errstate(invalid="ignore"):
        f1 = np.where(t > t_light, 2.0 * (t - t_light) * D / (3.0 * dx), 0.0)
    f2 = (1.0 - rel_volume) / one_minus_vcj
    f = {1: f2, 2: f1}.get(int(beta), np.maximum(f1, f2))
    return np.where(f_old >= 1.0, 1.0, np.clip(f, 0.0, 1.0))
