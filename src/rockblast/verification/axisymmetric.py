"""Axisymmetric SPH verification set-ups (rockblast.sph.axisymmetric) with their closed
forms: the breathing vibration of a free elastic sphere, and of a long free cylinder
(axisymmetric, a slice between two mirror planes across the axis) against that of a free
disc in plane strain (the same closed form, and the same test for the plain 2D passes);
a plane P-wave along the axis in uniaxial strain (:func:`axial_column`, optionally with
a dashpot end); a centrally lit sphere of explosive (:func:`spherical_charge`). The
pressurised spherical cavity is rockblast.verification.sphere's, ``axisymmetric=True``.

Breathing modes: u_r = U j₁(kR) (sphere) or U J₁(kR) (plane-strain disc) with a free
surface σ_rr(a) = 0 give (Love, A Treatise on the Mathematical Theory of Elasticity, §§
195, 196; Lamb 1882)

    sphere:  ξ cot ξ = 1 − (ξ²/4)(c_p/c_s)²,
    cylinder (plane strain) and disc:  ξ J₀(ξ) = 2 (c_s/c_p)² J₁(ξ),

ξ = ω a / c_p: the fundamental period T = 2π a/(ξ₁ c_p). The body starts with the
fundamental's own velocity field (v_r ∝ j₁(ξ₁R/a) or J₁(ξ₁r/a), so that no other mode
beats with it); the period is read from the zero crossings of the surface particles'
mean radial velocity.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq
from scipy.special import j0, j1, spherical_jn

from rockblast.simulation.case import Case
from rockblast.sph.solver import SPHConfig
from rockblast.sph.state import ParticleState
from rockblast.verification.setups import H_FACTOR, elastic_material, lattice, p_wave_speed


def _speeds(E, nu, rho):
    G = E / (2.0 * (1.0 + nu))
    return p_wave_speed(E, nu, rho), math.sqrt(G / rho)


def breathing_xi(nu: float, body: str) -> float:
    """First root ξ₁ of the breathing-mode equation (module docstring)."""
    ratio2 = 2.0 * (1.0 - nu) / (1.0 - 2.0 * nu)  # (c_p/c_s)²
    if body == "sphere":

        def f(xi):
            return xi * math.cos(xi) - math.sin(xi) * (1.0 - 0.25 * xi * xi * ratio2)
    else:

        def f(xi):
            return xi * j0(xi) - 2.0 / ratio2 * j1(xi)

    grid = np.linspace(0.3, 8.0, 400)
    vals = [f(g) for g in grid]
    k = next(i for i in range(len(grid) - 1) if vals[i] * vals[i + 1] < 0)
    return float(brentq(f, grid[k], grid[k + 1], xtol=1e-14))


def breathing_period(a, E, nu, rho, body) -> float:
    c_p, _ = _speeds(E, nu, rho)
    return 2.0 * math.pi * a / (breathing_xi(nu, body) * c_p)


def _state(x, dx, rho, v, axisym):
    """Cell-centred particles; mass ρ r dx² per radian when axisymmetric."""
    r = x[:, 0] if axisym else 1.0
    mass = rho * dx * dx * np.broadcast_to(r, (x.shape[0],))
    return ParticleState.from_arrays(
        2, x, mass, np.full(x.shape[0], rho), np.full(x.shape[0], H_FACTOR * dx), v=v,
        dx0=np.full(x.shape[0], dx),
    )  # fmt: skip


def breathing_body(n=20, a=1.0, E=1e7, nu=0.25, rho=1000.0, rate=1e-3, body="sphere") -> Case:
    """A free elastic body of radius a, n particles across a, starting at v = rate·c_p/a
    times the radial vector: "sphere" (axisymmetric quarter, r ≥ 0, z ≥ 0), "cylinder"
    (axisymmetric, r < a, 0 < z < 4 dx between mirror planes: plane strain along z) or
    "disc" (a quarter of a plane-strain disc, the plain 2D passes)."""
    dx = a / n
    if body == "cylinder":
        x = lattice([0.0, 0.0], [a, 4 * dx], dx)
        radial = x * np.array([1.0, 0.0])
        mirrors = [(0, 0.0), (1, 0.0), (1, 4 * dx)]
    else:
        x = lattice([0.0, 0.0], [a, a], dx)
        x = x[np.hypot(x[:, 0], x[:, 1]) < a]
        radial = x
        mirrors = [(0, 0.0), (1, 0.0)]
    c_p, _ = _speeds(E, nu, rho)
    dist = np.hypot(radial[:, 0], radial[:, 1])
    if body == "sphere":
        xi = breathing_xi(nu, "sphere")
        shape = spherical_jn(1, xi * dist / a) / spherical_jn(1, xi)
    else:
        xi = breathing_xi(nu, "disc")
        shape = j1(xi * dist / a) / j1(xi)
    v = rate * c_p * (shape / dist)[:, None] * radial
    axisym = body in ("sphere", "cylinder")
    st = _state(x, dx, rho, v, axisym)
    cfg = SPHConfig(symmetry=mirrors, axisymmetric=axisym, artificial_stress=False)
    surface = np.flatnonzero(np.hypot(radial[:, 0], radial[:, 1]) > a - 1.5 * dx)
    meta = {
        "period": breathing_period(a, E, nu, rho, "sphere" if body == "sphere" else "disc"),
        "radial": np.array([1.0, 0.0]) if body == "cylinder" else None,
        "surface": st.id[surface].copy(),
        "c_p": c_p,
    }
    return Case(st, [elastic_material(E, nu, rho)], cfg, meta)


def mean_radial_velocity(solver, ids, axis=None) -> float:
    """Mean of v·x/|x| over the particles ``ids`` (the breathing surface's speed); with
    ``axis`` (a unit vector), of v along it."""
    s = solver.state
    rows = np.searchsorted(s.id, ids) if np.all(np.diff(s.id) > 0) else None
    if rows is None:
        order = np.argsort(s.id)
        rows = order[np.searchsorted(s.id[order], ids)]
    x, v = s.x[rows], s.v[rows]
    if axis is not None:
        return float(np.mean(v @ axis))
    return float(np.mean(np.sum(x * v, axis=1) / np.hypot(x[:, 0], x[:, 1])))


def measured_period(case: Case, periods=2.2, cfl_dt=None):
    """Step the case for ``periods`` closed-form periods; the mean spacing of the upward
    zero crossings of the surface's radial velocity, and the number of crossings."""
    sph = case.solver()
    t_end = periods * case.meta["period"]
    t, u = [], []
    while sph.time < t_end:
        sph.step(sph.stable_dt() if cfl_dt is None else cfl_dt)
        t.append(sph.time)
        u.append(mean_radial_velocity(sph, case.meta["surface"], case.meta["radial"]))
    t, u = np.array(t), np.array(u)
    up = np.flatnonzero((u[:-1] < 0.0) & (u[1:] >= 0.0))
    tc = t[up] - u[up] * (t[up + 1] - t[up]) / (u[up + 1] - u[up])
    # downward crossings too: half periods
    dn = np.flatnonzero((u[:-1] > 0.0) & (u[1:] <= 0.0))
    td = t[dn] - u[dn] * (t[dn + 1] - t[dn]) / (u[dn + 1] - u[dn])
    cross = np.sort(np.concatenate([tc, td]))
    if cross.size < 2:
        return math.nan, cross.size
    return float(2.0 * np.mean(np.diff(cross))), int(cross.size)


def axial_column(
    n: int = 200,
    length: float = 1.0,
    layers: int = 6,
    E: float = 50e9,
    nu: float = 0.25,
    rho: float = 2700.0,
    v0: float = 0.1,
    absorbing: bool = False,
) -> Case:
    """Uniaxial strain along the axis: a column r < R = ``layers``·Δx, 0 < z < length
    (n particles along), the axis and a mirror at r = R (no radial motion at the
    mirror), free ends; the part z < 0.3 L starts at v_z = v0, the rest at rest: the
    axisymmetric twin of :func:`rockblast.verification.setups.elastic_strip`, fronts of
    half the jump running at c_p = √((K + 4G/3)/ρ), with v_r = 0 for all time in the
    continuum (σ_rr = σ_θθ, the hoop terms cancel the flux's). Probes on the middle ring
    at 0.45 L and 0.65 L. ``absorbing``: Lysmer–Kuhlemeyer dashpots on the end z = L
    (in-plane length Δx per particle, the solver takes the ring's r·Δx), which take the
    front without reflection."""
    from rockblast.sph.state import VISCOUS
    from rockblast.verification.setups import _nearest, make_state

    dx = length / n
    R = layers * dx
    x = lattice([0.0, 0.0], [R, length], dx)
    v = np.zeros_like(x)
    v[x[:, 1] < 0.3 * length, 1] = v0
    st = make_state(x, dx, rho, v=v)
    st.mass *= st.x[:, 0]  # rings: per radian
    if absorbing:
        end = st.x[:, 1] > length - dx
        st.flags[end] |= VISCOUS
        st.bnormal[end] = (0.0, 1.0)
        st.barea[end] = dx
    c_p = p_wave_speed(E, nu, rho)
    mid = (layers // 2 + 0.5) * dx
    probes = [_nearest(st, [mid, 0.45 * length]), _nearest(st, [mid, 0.65 * length])]
    meta = {
        "c_p": c_p,
        "v0": v0,
        "probes": probes,
        "probe_z": [float(st.x[i, 1]) for i in probes],
        "t_end": 0.45 * length / c_p,
        "dx": dx,
    }
    cfg = SPHConfig(symmetry=[(0, 0.0), (0, R)], axisymmetric=True)
    return Case(st, [elastic_material(E, nu, rho)], cfg, meta)


def spherical_charge(material, radius: float = 0.05, n: int = 100) -> Case:
    """A sphere of explosive of the given radius (n particles across it), lit at its
    centre at t = 0, free outer surface: a quarter of the meridian plane (r, z) ≥ 0
    with the axis and z = 0 mirrors, masses per radian. Programmed burn from the
    material's D and P_CJ as :func:`rockblast.verification.setups.detonation_tube`
    (e = E0/ρ0, t_l = |x|/D): a diverging spherical front that runs at D."""
    from rockblast.materials.programmed_burn import lighting_times
    from rockblast.materials.table import SolverMaterial
    from rockblast.verification.setups import make_state

    eos = material.eos
    rho0 = eos.rho0
    dx = radius / n
    x = lattice([0.0, 0.0], [radius, radius], dx)
    x = x[np.hypot(x[:, 0], x[:, 1]) < radius]
    st = make_state(x, dx, rho0, e=eos.E0 / rho0)
    st.mass *= st.x[:, 0]  # rings: per radian
    st.t_light[:] = lighting_times(x, np.zeros((1, 2)), [0.0], material.burn.D)
    spec = SolverMaterial(material.name, eos, burn=material.burn)
    cfg = SPHConfig(symmetry=[(0, 0.0), (1, 0.0)], axisymmetric=True)
    meta = {"D": material.burn.D, "P_CJ": material.burn.P_CJ, "radius": radius, "dx": dx}
    return Case(st, [spec], cfg, meta)
