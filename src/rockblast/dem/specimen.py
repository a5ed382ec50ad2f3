"""Bonded specimens: discs packed in a box by radius expansion, then bonded (PFC's way,
Potyondy & Cundall 2004, IJRMMS 41:1329–1364, §3.1 "the material-genesis procedure").

1. Radii uniform in [r_min, r_max] are drawn from ``seed`` until their area reaches
   (1 − n) W H (n the target porosity); all are then scaled by the one factor f
   (|f − 1| ≤ π r_max²/(2(1 − n)WH)) that makes the porosity exactly n.
2. The discs are placed at random in the box at half their size and grown to it in
   ``stages`` steps, the deep overlaps of each removed geometrically (rockblast.dem.settle.
   separate) and, once the discs cover 70 % of the box, the packing cycled with local
   damping and no friction until quiet (kinetic energy below 10⁻⁴ of the contacts' strain
   energy, or ``cycles`` steps): a dense, isotropic packing held by the walls.
3. Locked-in stress: growth to a dense packing leaves the contacts loaded (hundreds of MPa
   at n = 0.16 with sandstone's stiffness). The radii are reduced by the one factor that
   halves the contacts' mean stress (:func:`contact_stress`), the packing cycled, and again
   until it is below 2 ``sigma0`` or ``relax`` rounds are done: P&C's isotropic-stress
   installation (σ0 = 0.1 MPa theirs); ASSUMED: halving per round keeps the packing
   jammed, one jump to σ0 opens most contacts (tried: porosity 0.22, 3 % of the discs
   bonded). The porosity rises a little (0.16 → 0.19 measured) and is reported.
4. Bonds are installed on every pair in contact or within 10⁻³ of the smaller radius
   (rockblast.dem.bonded.bond_pairs). Floating discs (no bond) are kept and counted.

Everything follows from the seed: the same arguments give the same specimen, bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from rockblast.dem.bonded import BondedDEMSystem, BondParams, Bonds, bond_pairs, make_bonds
from rockblast.dem.settle import separate
from rockblast.dem.state import DiscState, discs
from rockblast.dem.walls import chain
from rockblast.errors import InputError


@dataclass
class Specimen:
    """A packed, bonded specimen: ``state`` (discs at rest, walls gone), ``bonds``, the box
    ``width`` × ``height`` it was packed in, its ``porosity`` after step 3, the number
    of discs with no bond (``floaters``), the DEM steps cycled and the locked-in stress."""

    state: DiscState
    bonds: Bonds
    width: float
    height: float
    porosity: float
    floaters: int
    steps: int
    locked_stress: float  # Pa, the contacts' mean stress left when bonded


def _validate(width, height, r_min, r_max, porosity, stages):
    checks = (
        ("r_min", r_min, r_min > 0),
        ("r_max", r_max, r_max >= r_min),
        ("porosity", porosity, 0.1 <= porosity < 0.6),  # 2D random packings reach ≈ 0.16
        ("width", width, width >= 6 * r_max),
        ("height", height, height >= 6 * r_max),
        ("stages", stages, stages >= 1),
    )
    for name, value, ok in checks:
        if not (math.isfinite(value) and ok):
            raise InputError(name, value, "out of range for a packed specimen")


def draw_radii(width, height, r_min, r_max, porosity, rng) -> np.ndarray:
    """Step 1 of the module docstring."""
    target = (1.0 - porosity) * width * height
    mean_area = math.pi * (r_min**2 + r_min * r_max + r_max**2) / 3.0
    r = rng.uniform(r_min, r_max, int(1.2 * target / mean_area) + 8)
    k = int(np.searchsorted(np.cumsum(math.pi * r**2), target)) + 1
    r = r[: min(k, r.size)]
    return r * math.sqrt(target / float(np.sum(math.pi * r**2)))


def _cycle(state, params, walls, cycles, chunk=200) -> int:
    none = make_bonds(state.r, [], params)
    system = BondedDEMSystem(
        state, params, bonds=none, walls=walls, gravity=(0.0, 0.0), check=False
    )
    dt = system.stable_dt()
    done = 0
    while done < cycles:
        system.advance(chunk, dt)
        done += chunk
        en = system.energies()
        if en["kinetic"] < 1e-4 * max(en["stored"], 1e-300):
            break
    return done


def pack(
    width, height, r_min, r_max, porosity, density, params: BondParams, seed=0,
    stages=4, cycles=3000, sigma0=0.1e6, relax=12,
) -> Specimen:  # fmt: skip
    """A bonded specimen of ``params`` in a ``width`` × ``height`` box (module docstring).
    ``density`` is the discs' solid density (kg/m³)."""
    _validate(width, height, r_min, r_max, porosity, stages)
    rng = np.random.default_rng(seed)
    r = draw_radii(width, height, r_min, r_max, porosity, rng)
    lo, hi = r[:, None], np.array([width, height]) - r[:, None]
    x = rng.uniform(size=(r.size, 2)) * (hi - lo) + lo
    box = chain([[0.0, 0.0], [width, 0.0], [width, height], [0.0, height], [0.0, 0.0]])
    packing = replace(params, friction=0.0, local_damping=0.7)
    steps = 0
    for stage in range(1, stages + 1):
        st = discs(x, r * (0.5 + 0.5 * stage / stages), density)
        separate(st, box, sweeps=200, tol=0.05)  # no deep overlap to explode on release
        if np.sum(math.pi * st.r**2) > 0.7 * width * height:  # loose: geometry was enough
            steps += _cycle(st, packing, box, cycles)
        x = st.x
    kn, area = params.contact().kn, width * height * params.thickness
    for _ in range(relax):
        sigma = contact_stress(x, r, kn, area)
        if sigma <= 2.0 * sigma0:
            break
        # halve it at most per round, so that the packing stays jammed as it relaxes
        m = _isotropic_factor(x, r, kn, area, max(0.5 * sigma, sigma0))
        r = r * m
        st = discs(x, r, density)
        steps += _cycle(st, packing, box, cycles // 4)
        x = st.x
    pairs = bond_pairs(x, r)
    floaters = r.size - np.unique(pairs).size
    por = 1.0 - float(np.sum(math.pi * r**2)) / (width * height)
    locked = contact_stress(x, r, kn, area)
    return Specimen(discs(x, r, density), make_bonds(r, pairs, params), width, height, por,
                    int(floaters), steps, locked)  # fmt: skip


def _contacts(x, r):
    pairs = bond_pairs(x, r, gap=0.0)
    i, j = pairs[:, 0], pairs[:, 1]
    return np.hypot(*(x[i] - x[j]).T), r[i] + r[j]


def contact_stress(x, r, kn, area, m=1.0) -> float:
    """Mean stress Σ f_c d_c / (2A) of the contacts (f_c = k_n max(m(r_i + r_j) − d_c, 0)),
    the 2D average stress of a packing (Christoffersen, Mehrabadi & Nemat-Nasser 1981,
    J. Appl. Mech. 48:339–344), for the radii scaled by m."""
    d, rr = _contacts(x, r)
    return float(np.sum(kn * np.maximum(m * rr - d, 0.0) * d)) / (2.0 * area)


def _isotropic_factor(x, r, kn, area, target) -> float:
    """The factor m ≤ 1 on all radii that brings :func:`contact_stress` to ``target``
    (bisection; the contact set of m = 1)."""
    d, rr = _contacts(x, r)

    def stress(m):
        return float(np.sum(kn * np.maximum(m * rr - d, 0.0) * d)) / (2.0 * area)

    if d.size == 0 or stress(1.0) <= target:
        return 1.0
    lo, hi = float(np.min(d / rr)), 1.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if stress(mid) < target else (lo, mid)
    return lo
