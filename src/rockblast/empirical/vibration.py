"""Ground vibration from blasting: USBM scaled distance, Holmberg–Persson near field,
damage threshold. PPV in the units of the site constant K (mm/s for K = 700 below).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import quad

from rockblast.errors import InputError


def scaled_distance(distance, charge_per_delay):
    """Square-root scaled distance SD = R/√W (m/kg^½) (Duvall & Fogelson, USBM RI 5968,
    1962; Siskind et al., USBM RI 8507, 1980)."""
    return np.asarray(distance, float) / np.sqrt(np.asarray(charge_per_delay, float))


def usbm_ppv(distance, charge_per_delay, k, beta):
    """PPV = K (R/√W)^(−β), K and β site constants (USBM: Duvall & Fogelson 1962,
    RI 5968)."""
    return k * scaled_distance(distance, charge_per_delay) ** (-beta)


def usbm_max_charge(distance, ppv_limit, k, beta):
    """Largest charge per delay keeping PPV ≤ limit at R: W = R² (PPV/K)^(2/β)."""
    return np.asarray(distance, float) ** 2 * (np.asarray(ppv_limit, float) / k) ** (2 / beta)


def holmberg_persson_ppv(
    r0, x0, charge_top, charge_bottom, linear_charge, k=700.0, alpha=0.7, beta=1.5
):
    """Near-field PPV of a column charge (Holmberg & Persson, "Design of tunnel perimeter
    blasthole patterns to prevent rock damage", Tunnelling '79, IMM London 1979):

        PPV = K [q ∫_{x_top}^{x_bottom} dx / (r0² + (x − x0)²)^(β/2α)]^α

    q the linear charge (kg/m), x along the hole, the point at distance r0 from the hole
    axis, level x0 along it. K = 700 mm/s, α = 0.7, β = 1.5 are the usual constants
    (Holmberg & Persson 1979; unverified). The integral is evaluated with x − x0 = r0 tan φ,
    which makes the integrand r0^(1−β/α) cos^(β/α − 2)φ smooth over the charge; adaptive
    quadrature.
    """
    r0, x0, xt, xb = np.broadcast_arrays(
        *(np.asarray(a, float) for a in (r0, x0, charge_top, charge_bottom))
    )
    if np.any(r0 <= 0):
        raise InputError("r0", r0.tolist(), "distance from the hole axis must be > 0")
    p = beta / alpha

    def one(r, x, top, bottom):
        phi1, phi2 = np.arctan((top - x) / r), np.arctan((bottom - x) / r)
        val, _ = quad(
            lambda phi: np.cos(phi) ** (p - 2.0), phi1, phi2, epsabs=0.0, epsrel=1e-12, limit=200
        )
        return r ** (1.0 - p) * val

    integral = np.vectorize(one, otypes=[float])(r0, x0, xt, xb)
    return k * (linear_charge * integral) ** alpha


def damage_threshold_ppv(tensile_strength, p_wave_speed, youngs_modulus):
    """Critical PPV for tensile damage, PPV_c = σt Vp / E (m/s): a plane P wave carries
    strain ε = PPV/Vp, failing when E ε reaches σt (Persson, Holmberg & Lee, Rock Blasting and
    Explosives Engineering, CRC 1994)."""
    return np.asarray(tensile_strength, float) * p_wave_speed / youngs_modulus


#: Charges firing within this window count as one delay (USBM practice, Siskind et al. 1980).
DELAY_WINDOW_S = 8e-3


def charge_per_delay(charge_masses, delays, window=DELAY_WINDOW_S) -> float:
    """Largest charge W (kg) detonated within any ``window`` (s) of the firing times: the
    "maximum charge per delay" of the scaled distance (Siskind et al., USBM RI 8507)."""
    q = np.asarray(charge_masses, float).ravel()
    t = np.asarray(delays, float).ravel()
    if q.size == 0 or q.shape != t.shape:
        raise InputError("charge_masses", q.size, "need one charge per firing time")
    order = np.argsort(t, kind="stable")
    q, t = q[order], t[order]
    end = np.searchsorted(t, t + window * (1 - 1e-12), side="left")
    csum = np.concatenate([[0.0], np.cumsum(q)])
    return float(np.max(csum[end] - csum[np.arange(t.size)]))


def fit_usbm(scaled, ppv) -> dict:
    """Site constants K, β of PPV = K SD^(−β) by least squares on log PPV = log K − β log SD
    (the usual regression of blast-vibration records, Siskind et al. 1980); K in the units
    of ``ppv``. Returns {"k", "beta", "r2", "n"}; at least two distinct distances."""
    sd, v = np.asarray(scaled, float).ravel(), np.asarray(ppv, float).ravel()
    ok = np.isfinite(sd) & np.isfinite(v) & (sd > 0) & (v > 0)
    if np.unique(sd[ok]).size < 2:
        raise InputError("scaled_distance", sd.tolist(), "need two distinct distances to fit")
    x, y = np.log(sd[ok]), np.log(v[ok])
    slope, intercept = np.polyfit(x, y, 1)
    resid = y - (intercept + slope * x)
    tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(resid**2)) / tot if tot > 0 else 1.0
    return {"k": float(np.exp(intercept)), "beta": float(-slope), "r2": r2, "n": int(ok.sum())}
