"""Brazilian (diametral compression) test of a bonded disc specimen, as P&C 2004 (IJRMMS
41:1329–1364, §3.2) run it for their PFC2D rocks, and the closed-form stress field it is
checked against.

A disc of diameter D is carved from a packed specimen (rockblast.dem.specimen; the discs
wholly inside the circle and the bonds between them are kept) and brought to rest. The
discs at its surface within ±α of the top and of the bottom pole are the platens: the
bottom ones fixed, the top ones heavy (mass ×10¹²), not rotating, exempt from local
damping and moved down at a constant speed, slow against the disc's transit time (the
uniaxial driver's rule, rockblast.dem.material_test). The load P (per unit thickness t)
is the bar's reaction on the top platen, m·a. The Brazilian tensile strength is

    σ_t = 2 P_max / (π D t)                                  (Hondros 1959; ISRM 1978)

the horizontal stress at the centre of an elastic disc under that load. Elastic field
(compression positive): two Flamant point loads at the poles plus a uniform biaxial
tension 2P/(πDt) (Timoshenko & Goodier, Theory of Elasticity, §41): σ_r = 2P cos θ/(π t ρ)
radially from each load point (ρ its distance, θ from the load's line). A load spread
over the arc ±α is the mean of such diametral pairs rotated by φ ∈ (−α, α) (each radial
pair passes through the centre). At the centre, for α → 0: σ_xx = −2P/(πDt) (tension),
σ_yy = 6P/(πDt).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rockblast.dem.bonded import BondedDEMSystem, BondParams, Bonds
from rockblast.dem.material_test import relaxed
from rockblast.dem.measure import average_stress
from rockblast.dem.state import discs
from rockblast.errors import InputError

HEAVY = 1e12  # mass and inertia factor of a driven platen disc


@dataclass(frozen=True)
class BrazilianResult:
    """``strength``: σ_t = 2P_max/(πDt) (Pa); ``load``, ``centre``: the load P (N per unit
    thickness t) and the centre-circle stress (σ_xx, σ_yy) at each sample up to the end;
    ``peak``: index of P_max; ``breaks_near_axis``: fraction of the bond breaks up to the
    peak whose bond lay within D/4 of the loaded diameter."""

    strength: float
    diameter: float
    load: np.ndarray
    centre: np.ndarray
    peak: int
    breaks_tension: int
    breaks_shear: int
    breaks_near_axis: float
    steps: int


def carve_disc(specimen, params: BondParams, diameter: float | None = None):
    """(x, r, solid density, bonds, centre) of the disc of ``diameter`` (default: the
    specimen's smaller side less 2 r_max) carved from the relaxed specimen."""
    x, bonds = relaxed(specimen, params)
    r = specimen.state.r
    rho_s = specimen.state.mass / (math.pi * r**2)
    side = min(specimen.width, specimen.height)
    d = side - 2.0 * float(r.max()) if diameter is None else float(diameter)
    if not 0 < d <= side:
        raise InputError("diameter", d, f"must be positive and fit the specimen ({side:g} m)")
    centre = np.array([0.5 * specimen.width, 0.5 * specimen.height])
    keep = np.hypot(*(x - centre).T) + r <= 0.5 * d
    new = np.full(r.size, -1, np.int64)
    new[keep] = np.arange(int(keep.sum()))
    both = keep[bonds.pair[:, 0]] & keep[bonds.pair[:, 1]]
    carved = Bonds(
        new[bonds.pair[both]], bonds.force[both].copy(), bonds.geo[both].copy(),
        bonds.strength[both].copy(),
    )  # fmt: skip
    return x[keep], r[keep], rho_s[keep], carved, centre


def brazilian(specimen, params: BondParams, diameter=None, arc_deg=10.0, transits=10.0,
              drop=0.7, chunk=50, max_strain=0.01, measure=0.25) -> BrazilianResult:  # fmt: skip
    """Load the carved disc between its pole platens (module docstring) until the load
    falls below ``drop`` × its peak or the platens' approach reaches ``max_strain`` × D;
    the centre stress is averaged over a circle of ``measure`` × D/2."""
    x, r, rho, bonds, c = carve_disc(specimen, params, diameter)
    d = 2.0 * float(np.max(np.hypot(*(x - c).T) + r))
    rmax = float(r.max())
    dist = np.hypot(*(x - c).T)
    polar = np.degrees(np.arctan2(np.abs(x[:, 0] - c[0]), np.abs(x[:, 1] - c[1])))
    rim = dist + r > 0.5 * d - 2.0 * rmax
    top = rim & (x[:, 1] > c[1]) & (polar < arc_deg)
    bottom = rim & (x[:, 1] < c[1]) & (polar < arc_deg)
    if top.sum() < 2 or bottom.sum() < 2:
        raise InputError("arc_deg", arc_deg, "too narrow: fewer than two platen discs")
    st = discs(x, r, rho)
    st.fixed[bottom] = True
    st.mass[top] *= HEAVY
    st.inertia[top] *= HEAVY
    st.rotates[top] = False
    system = BondedDEMSystem(st, params, bonds=bonds, gravity=(0, 0), undamped=top)
    dt = system.stable_dt()
    cp = math.sqrt(params.bond_modulus / float(np.mean(rho)))
    speed = 1e-4 * d / (transits * d / cp)
    st.v[top, 1] = -speed
    load, centre = [], []
    peak = 0.0
    while True:
        system.advance(chunk, dt)
        p = float(np.sum(st.mass[top] * system.acc[top, 1]))  # the disc pushes the platen up
        sig = average_stress(system, c, measure * 0.5 * d, params.thickness)
        load.append(p)
        centre.append((sig[0, 0], sig[1, 1]))
        peak = max(peak, p)
        approach = speed * system.time / d
        if (peak > 0 and p < drop * peak and approach > 1e-4) or approach > max_strain:
            break
    load, centre = np.array(load), np.array(centre)
    k = int(np.argmax(load))
    kinds = system.breaks["kind"]
    near = 0.0
    if kinds:
        t_peak = (k + 1) * chunk * dt
        ii = np.array(system.breaks["i"])
        jj = np.array(system.breaks["j"])
        upto = np.array(system.breaks["time"]) <= t_peak * (1 + 1e-12)
        if upto.any():
            mid = 0.5 * (x[ii[upto]] + x[jj[upto]])
            near = float(np.mean(np.abs(mid[:, 0] - c[0]) < 0.25 * d))
    return BrazilianResult(
        2.0 * peak / (math.pi * d * params.thickness), d, load, centre, k,
        kinds.count("tension"), kinds.count("shear"), near, system.step_count,
    )  # fmt: skip


def flamant_disc_stress(points, load, diameter, thickness=1.0, arc_deg=0.0, n_arc=41):
    """Elastic stress (k, 2, 2), compression positive, at ``points`` (k, 2) relative to the
    disc's centre, for the diametral load ``load`` spread over ±``arc_deg`` at both poles
    (module docstring)."""
    pts = np.asarray(points, float).reshape(-1, 2)
    rad = 0.5 * diameter
    phis = np.radians(np.linspace(-arc_deg, arc_deg, n_arc)) if arc_deg > 0 else np.zeros(1)
    out = np.zeros((pts.shape[0], 2, 2))
    for phi in phis:
        for sgn in (1.0, -1.0):  # the load at the top pole pushes down, the bottom one up
            a = sgn * rad * np.array([math.sin(phi), math.cos(phi)])  # load point
            dvec = pts - a
            rho = np.hypot(dvec[:, 0], dvec[:, 1])
            e = dvec / rho[:, None]
            inward = -a / rad  # the load's line of action, into the disc
            cos_t = e @ inward
            s_r = 2.0 * load * cos_t / (math.pi * thickness * rho)
            out += s_r[:, None, None] * e[:, :, None] * e[:, None, :]
        out -= 2.0 * load / (math.pi * diameter * thickness) * np.eye(2)
    return out / phis.size


def flamant_disc_mean(load, diameter, radius, thickness=1.0, arc_deg=0.0, n=60):
    """Mean of :func:`flamant_disc_stress` over a centred circle of ``radius`` (polar
    midpoint quadrature, n × 4n points)."""
    rr = (np.arange(n) + 0.5) / n * radius
    th = (np.arange(4 * n) + 0.5) / (4 * n) * 2 * math.pi
    R, T = np.meshgrid(rr, th, indexing="ij")
    pts = np.column_stack([(R * np.cos(T)).ravel(), (R * np.sin(T)).ravel()])
    s = flamant_disc_stress(pts, load, diameter, thickness, arc_deg)
    w = R.ravel()
    return np.tensordot(w, s, axes=1) / w.sum()


__all__ = ["BrazilianResult", "brazilian", "carve_disc", "flamant_disc_mean",
           "flamant_disc_stress"]  # fmt: skip
