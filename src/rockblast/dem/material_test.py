"""Uniaxial tests of a bonded specimen (rockblast.dem.specimen): unconfined compression and
direct tension between platens, reporting strength, Young's modulus and Poisson's ratio
the way P&C 2004 (IJRMMS 41:1329–1364, §3.2) do for their PFC2D specimens.

The discs within 2 r_max of the bottom are the fixed platen, those within 2 r_max of the
top the moving one: heavy (mass ×10¹²), not rotating, exempt from local damping, moved at
a constant speed, so that the bar's reaction on them is m·a. The loading is slow against
the specimen's transit time h/c (c = √(Ē/ρ) an estimate): ``transits`` per 10⁻⁴ strain
(ASSUMED 10: in the P-wave bar the modulus was within 1.5 % of its slowest value then).
Stress σ = F/w (per unit thickness), axial strain the platens' approach over their initial
distance, lateral strain from the mean x of the discs near both sides in the middle half
of the height. E and ν are the
secant slopes between 25 % and 50 % of the peak (P&C take E, ν at 50 %).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rockblast.dem.bonded import BondedDEMSystem, BondParams, Bonds
from rockblast.dem.state import discs


@dataclass(frozen=True)
class UniaxialResult:
    strength: float  # Pa, peak |σ|
    modulus: float  # Pa
    poisson: float
    peak_strain: float
    breaks_tension: int
    breaks_shear: int
    steps: int


def _copy(b: Bonds) -> Bonds:
    return Bonds(b.pair.copy(), b.force.copy(), b.geo.copy(), b.strength.copy())


def relaxed(specimen, params: BondParams, steps=3000):
    """The specimen out of its box, brought to rest with local damping: (x, bonds)."""
    st = discs(
        specimen.state.x, specimen.state.r, specimen.state.mass / (math.pi * specimen.state.r**2)
    )
    system = BondedDEMSystem(st, params, bonds=_copy(specimen.bonds), gravity=(0.0, 0.0))
    system.advance(steps, system.stable_dt())
    return st.x.copy(), system.bonds


def uniaxial(specimen, params: BondParams, tension=False, transits=10.0, max_strain=0.02,
             drop=0.7, chunk=50) -> UniaxialResult:  # fmt: skip
    """Compress (or pull, ``tension``) ``specimen`` along y until the stress falls below
    ``drop`` × its peak or the strain reaches ``max_strain`` (module docstring)."""
    x, bonds = relaxed(specimen, params)
    r = specimen.state.r
    rho_s = specimen.state.mass / (math.pi * r**2)
    st = discs(x, r, rho_s)
    rmax = float(r.max())
    bottom, top = x[:, 1] < x[:, 1].min() + 2 * rmax, x[:, 1] > x[:, 1].max() - 2 * rmax
    st.fixed[bottom] = True
    st.mass[top] *= 1e12
    st.inertia[top] *= 1e12
    st.rotates[top] = False
    system = BondedDEMSystem(st, params, bonds=bonds, gravity=(0, 0), undamped=top)
    dt = system.stable_dt()
    length = x[top, 1].mean() - x[bottom, 1].mean()
    # lateral strain over the middle half of the height, away from the platens' grip
    y0, y1 = x[:, 1].min(), x[:, 1].max()
    body = ~(top | bottom) & (np.abs(x[:, 1] - 0.5 * (y0 + y1)) < 0.25 * (y1 - y0))
    left = body & (x[:, 0] < x[:, 0].min() + 2 * rmax)
    right = body & (x[:, 0] > x[:, 0].max() - 2 * rmax)
    width0 = x[right, 0].mean() - x[left, 0].mean()
    c = math.sqrt(params.bond_modulus / float(np.mean(rho_s)))
    speed = 1e-4 * length / (transits * length / c)
    st.v[top, 1] = speed if tension else -speed
    sig, eps, lat = [], [], []
    peak = 0.0
    while True:
        system.advance(chunk, dt)
        force = float(np.sum(st.mass[top] * system.acc[top, 1]))
        s = (-force if tension else force) / specimen.width
        sig.append(s)
        eps.append(speed * system.time / length)
        lat.append((st.x[right, 0].mean() - st.x[left, 0].mean()) / width0 - 1.0)
        peak = max(peak, s)
        if (peak > 0 and s < drop * peak and eps[-1] > 1e-4) or eps[-1] > max_strain:
            break
    sig, eps, lat = np.array(sig), np.array(eps), np.array(lat)
    k = int(np.argmax(sig))
    win = (sig[: k + 1] >= 0.25 * peak) & (sig[: k + 1] <= 0.5 * peak)
    kinds = system.breaks["kind"]
    # lateral over axial strain: expansion in compression, contraction in tension
    nu = _slope(eps, lat, k, win) * (-1.0 if tension else 1.0)
    counts = (kinds.count("tension"), kinds.count("shear"), system.step_count)
    return UniaxialResult(peak, _slope(eps, sig, k, win), nu, float(eps[k]), *counts)


def _slope(x, y, k, win) -> float:
    """Slope of y over x in the window ``win`` of the samples up to the peak ``k``."""
    if win.sum() < 3:
        return math.nan
    return float(np.polyfit(x[: k + 1][win], y[: k + 1][win], 1)[0])


__all__ = ["UniaxialResult", "relaxed", "uniaxial"]
