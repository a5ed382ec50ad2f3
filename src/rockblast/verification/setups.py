"""Set-ups of the SPH verification cases: one path shared by the tests and benchmarks.

Every builder returns a :class:`Case`: the particle state, the materials (indexed by
``state.mat``), the solver configuration and ``meta`` (what the checks need: probe ids,
reference values, end time). Lattices are cell-centred squares of spacing dx with
mass ρ dx^dim and h = 1.3 dx unless said otherwise.
"""

from __future__ import annotations

import math

import numpy as np

from rockblast.materials.eos.ideal_gas import IdealGasEOS
from rockblast.materials.eos.linear import LinearEOS
from rockblast.materials.programmed_burn import lighting_times
from rockblast.materials.strength.elastic import Elastic
from rockblast.materials.table import SolverMaterial

# every set-up returns the one case type (re-exported here for the set-ups' users)
from rockblast.simulation.case import Case
from rockblast.sph.solver import SPHConfig
from rockblast.sph.state import FIXED, VISCOUS, ParticleState

H_FACTOR = 1.3


def lattice(lo, hi, dx: float) -> np.ndarray:
    """Cell-centred points lo + (i + ½)dx filling the box [lo, hi] (N, dim)."""
    lo = np.atleast_1d(np.asarray(lo, dtype=float))
    hi = np.atleast_1d(np.asarray(hi, dtype=float))
    axes = [
        lo[k] + dx * (np.arange(int(round((hi[k] - lo[k]) / dx))) + 0.5) for k in range(lo.size)
    ]
    grid = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grid], axis=1)


def make_state(
    x, dx, rho, mat=0, e=0.0, v=None, h_factor: float = H_FACTOR, nsv: int = 0
) -> ParticleState:
    x = np.asarray(x, dtype=float)
    dim = x.shape[1]
    rho = np.broadcast_to(np.asarray(rho, dtype=float), (x.shape[0],))
    dxa = np.broadcast_to(np.asarray(dx, dtype=float), (x.shape[0],))
    return ParticleState.from_arrays(
        dim, x, rho * dxa**dim, rho, h_factor * dxa, mat=mat, v=v, e=e, nsv=nsv, dx0=dxa
    )


def elastic_material(
    E: float, nu: float, rho: float, name: str = "elastic", **numerics
) -> SolverMaterial:
    """Linear EOS (K = E/(3(1 − 2ν))) with linear-elastic shear (G = E/(2(1 + ν)))."""
    K = E / (3.0 * (1.0 - 2.0 * nu))
    return SolverMaterial(name, LinearEOS(rho0=rho, K=K), Elastic.from_young(E, nu), **numerics)


def p_wave_speed(E: float, nu: float, rho: float) -> float:
    K, G = E / (3.0 * (1.0 - 2.0 * nu)), E / (2.0 * (1.0 + nu))
    return math.sqrt((K + 4.0 * G / 3.0) / rho)


def viscous_outer_edges(st: ParticleState, extent: float, dx: float) -> None:
    """Lysmer–Kuhlemeyer dashpots on the outer edges x = extent and y = extent of a
    quarter plane (symmetry on x = 0 and y = 0): the last row of particles on each edge,
    normals along the axes (diagonal at the corner, with √2 dx of boundary)."""
    edge_x = st.x[:, 0] > extent - dx
    edge_y = st.x[:, 1] > extent - dx
    st.flags[edge_x | edge_y] |= VISCOUS
    st.bnormal[edge_x, 0] = 1.0
    st.bnormal[edge_y & ~edge_x, 1] = 1.0
    st.bnormal[edge_x & edge_y] = math.sqrt(0.5)
    st.barea[edge_x | edge_y] = dx
    st.barea[edge_x & edge_y] = dx * math.sqrt(2.0)


def _nearest(state, point) -> int:
    d = ((state.x - np.asarray(point)) ** 2).sum(axis=1)
    return int(state.id[int(np.argmin(d))])


def elastic_strip(
    n: int = 200,
    length: float = 1.0,
    layers: int = 6,
    E: float = 50e9,
    nu: float = 0.25,
    rho: float = 2700.0,
    v0: float = 0.1,
    kernel: str = "cubic",
    dim: int = 2,
) -> Case:
    """Uniaxial-strain strip (2D, symmetry planes top and bottom; 3D: a square prism of
    ``layers`` × ``layers`` particles with symmetry planes on all four sides): the part
    x < 0.3 L starts at v0, the rest at rest. Two fronts of half the jump run out at
    c_p = √((K + 4G/3)/ρ); the midpoint of the right-going front (v = v0/4) crosses the
    probes at 0.45 L and 0.65 L, whatever the smearing of the front."""
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, not {dim}")
    dx = length / n
    H = layers * dx
    x = lattice([0.0] * dim, [length] + [H] * (dim - 1), dx)
    v = np.zeros_like(x)
    v[x[:, 0] < 0.3 * length, 0] = v0
    st = make_state(x, dx, rho, v=v)
    mid = [(layers // 2 + 0.5) * dx] * (dim - 1)
    cp = p_wave_speed(E, nu, rho)
    probes = [_nearest(st, [0.45 * length] + mid), _nearest(st, [0.65 * length] + mid)]
    meta = {
        "c_p": cp,
        "v0": v0,
        "probes": probes,
        "probe_x": [float(st.x[i, 0]) for i in probes],
        "t_end": 0.45 * length / cp,
    }
    mirrors = [(axis, c) for axis in range(1, dim) for c in (0.0, H)]
    cfg = SPHConfig(kernel=kernel, symmetry=mirrors)
    return Case(st, [elastic_material(E, nu, rho)], cfg, meta)


def elastic_block(
    n: int = 20,
    size: float = 1.0,
    E: float = 1e7,
    nu: float = 0.3,
    rho: float = 1000.0,
    v0: float = 1.0,
    dim: int = 2,
) -> Case:
    """A free elastic square (cube) with a smooth shear/bending velocity field and no
    boundaries: a closed system for energy and momentum conservation."""
    dx = size / n
    x = lattice([0.0] * dim, [size] * dim, dx)
    xi = x / size - 0.5
    v = np.zeros_like(x)
    v[:, 0] = v0 * np.sin(math.pi * xi[:, 1 % dim])
    v[:, -1] += 0.5 * v0 * np.cos(math.pi * xi[:, 0])
    return Case(
        make_state(x, dx, rho, v=v),
        [elastic_material(E, nu, rho)],
        SPHConfig(),
        {"c_p": p_wave_speed(E, nu, rho)},
    )


def oscillating_plate(
    dx: float = 0.002,
    L: float = 0.2,
    H: float = 0.02,
    E: float = 2e6,
    nu: float = 0.3975,
    rho: float = 1000.0,
    vf: float = 0.05,
    wall_layers: int = 3,
    xsph: float = 0.5,
    rigid_clamp: bool = False,
) -> Case:
    """Gray, Monaghan & Swift (2001) clamped plate as in PySPH's solid_mech example:
    plate −L/4 ≤ x ≤ L, |y| ≤ H/2 on a node lattice of spacing dx, clamped over x ≤ 0 by
    ``wall_layers`` of FIXED particles above, below and left; initial v_y of the first
    cantilever mode (kL = 1.875) with tip amplitude vf·c0, c0 = √(E/(3(1 − 2ν)ρ)).
    ``rigid_clamp`` also holds the plate particles inside the clamp (x ≤ 0): the
    sandwich clamp of PySPH lets the plate shear inside it, which lengthens the period
    by ~4 % beyond thin-plate theory (docs/sph.md)."""
    xs = np.arange(-L / 4, L + dx / 2, dx)
    ys = np.arange(-H / 2, H / 2 + dx / 2, dx)
    xp, yp = (a.ravel() for a in np.meshgrid(xs, ys, indexing="ij"))
    wx = np.arange(-L / 4, dx / 2, dx)
    walls = []
    for j in range(1, wall_layers + 1):
        walls += [
            np.stack([wx, np.full_like(wx, yp.max() + j * dx)], 1),
            np.stack([wx, np.full_like(wx, yp.min() - j * dx)], 1),
        ]
    ly = np.arange(yp.min() - wall_layers * dx, yp.max() + wall_layers * dx + dx / 2, dx)
    for j in range(1, wall_layers + 1):
        walls.append(np.stack([np.full_like(ly, xp.min() - j * dx), ly], 1))
    xw = np.concatenate(walls)
    x = np.concatenate([np.stack([xp, yp], 1), xw])
    c0 = math.sqrt(E / (3.0 * (1.0 - 2.0 * nu) * rho))
    kl = 1.875
    k = kl / L
    M, N = math.sin(kl) + math.sinh(kl), math.cos(kl) + math.cosh(kl)
    Q = 2.0 * (math.cos(kl) * math.sinh(kl) - math.sin(kl) * math.cosh(kl))
    v = np.zeros_like(x)
    on = np.arange(len(x)) < len(xp)
    on &= x[:, 0] > 0
    kx = k * x[on, 0]
    v[on, 1] = vf * c0 * (M * (np.cos(kx) - np.cosh(kx)) - N * (np.sin(kx) - np.sinh(kx))) / Q
    st = make_state(x, dx, rho, v=v)
    st.flags[len(xp) :] = FIXED
    if rigid_clamp:
        st.flags[: len(xp)][xp <= 1e-12] = FIXED
    G = E / (2 * (1 + nu))
    omega = math.sqrt(E * H**2 * k**4 / (12.0 * rho * (1.0 - nu**2)))
    tip = _nearest(st, (xp.max(), 0.0))
    meta = {
        "n_plate": len(xp),
        "n_wall": len(xw),
        "tip": tip,
        "period": 2 * math.pi / omega,
        "c0": c0,
        "G": G,
    }
    cfg = SPHConfig(kernel="cubic", xsph_eps=xsph)
    return Case(st, [elastic_material(E, nu, rho, "plate", av_alpha=1.0, av_beta=1.0)], cfg, meta)


def shock_tube(
    n_left: int = 400, gamma: float = 1.4, left=(1.0, 1.0), right=(0.125, 0.1), extent: float = 0.5
) -> Case:
    """Sod (1978) tube in 1D with equal-mass particles and walls (mirror planes) at
    ±extent; (ρ, p) left and right of x = 0; ideal gas, t_end = 0.2."""
    rho_l, p_l = left
    rho_r, p_r = right
    dxl = extent / n_left
    m = rho_l * dxl
    dxr = m / rho_r
    xl = -extent + dxl * (np.arange(n_left) + 0.5)
    nr = int(round(extent / dxr))
    xr = dxr * (np.arange(nr) + 0.5)
    x = np.concatenate([xl, xr])[:, None]
    rho = np.concatenate([np.full(n_left, rho_l), np.full(nr, rho_r)])
    dxa = np.concatenate([np.full(n_left, dxl), np.full(nr, dxr)])
    e = np.concatenate(
        [np.full(n_left, p_l / ((gamma - 1) * rho_l)), np.full(nr, p_r / ((gamma - 1) * rho_r))]
    )
    st = make_state(x, dxa, rho, e=e)
    # one fixed h for all (1.3 × the coarse spacing): with h following each particle's
    # volume the kernel sums are inconsistent across the contact and the two plateaus
    # split by ~±6 % (docs/sph.md)
    st.h[:] = H_FACTOR * dxr
    st.h0[:] = st.h
    gas = SolverMaterial("gas", IdealGasEOS(rho0=rho_l, gamma=gamma), adaptive_h=False)
    cfg = SPHConfig(symmetry=[(0, -extent), (0, extent)])
    return Case(st, [gas], cfg, {"gamma": gamma, "left": left, "right": right, "t_end": 0.2})


def detonation_tube(
    material, length: float = 0.1, n: int = 1000, dim: int = 1, layers: int = 4
) -> Case:
    """Column of explosive 0 ≤ x ≤ length lit at t = 0 over the rigid wall x = 0 (mirror
    plane); programmed burn from the material's D and P_CJ, e = E0/ρ0. 1D, or (dim 2, 3)
    a strip / square prism ``layers`` particles across with mirror planes on the
    transverse sides: the same plane detonation, t_l = x/D on every particle."""
    if dim not in (1, 2, 3):
        raise ValueError(f"dim must be 1, 2 or 3, not {dim}")
    eos = material.eos
    rho0 = eos.rho0
    dx = length / n
    H = layers * dx
    x = lattice([0.0] * dim, [length] + [H] * (dim - 1), dx)
    st = make_state(x, dx, rho0, e=eos.E0 / rho0)
    st.t_light[:] = lighting_times(x[:, :1], np.zeros((1, 1)), [0.0], material.burn.D)
    spec = SolverMaterial(material.name, eos, burn=material.burn)
    mirrors = [(0, 0.0)] + [(axis, c) for axis in range(1, dim) for c in (0.0, H)]
    cfg = SPHConfig(symmetry=mirrors)
    return Case(
        st, [spec], cfg, {"D": material.burn.D, "P_CJ": material.burn.P_CJ, "rho0": rho0, "dx": dx}
    )


def pressurised_cavity(
    a: float = 0.1,
    extent: float = 0.6,
    dx: float = 0.005,
    p0: float = 10e6,
    E: float = 50e9,
    nu: float = 0.25,
    rho: float = 2700.0,
    rho_gas: float = 1.35,
) -> Case:
    """Quarter of an elastic plane (symmetry x = 0, y = 0) with a cylindrical cavity of
    radius a filled with ideal gas at p0 (density ratio rock/gas ρ/ρ_gas), viscous
    (Lysmer–Kuhlemeyer) boundaries on x = extent and y = extent. Static limit (Lamé):
    σ_r = −p0 (a/r)², σ_θ = +p0 (a/r)²."""
    x = lattice([0.0, 0.0], [extent, extent], dx)
    r = np.sqrt((x**2).sum(1))
    gas = r < a
    gamma = 1.4
    e = np.where(gas, p0 / ((gamma - 1.0) * rho_gas), 0.0)
    st = make_state(x, dx, np.where(gas, rho_gas, rho), mat=np.where(gas, 1, 0), e=e)
    viscous_outer_edges(st, extent, dx)
    mats = [
        elastic_material(E, nu, rho, "rock"),
        SolverMaterial("gas", IdealGasEOS(rho0=rho_gas, gamma=gamma)),
    ]
    cfg = SPHConfig(symmetry=[(0, 0.0), (1, 0.0)])
    cp = p_wave_speed(E, nu, rho)
    return Case(st, mats, cfg, {"a": a, "p0": p0, "c_p": cp, "extent": extent})


def gas_rock_column(
    p_gas: float = 1e6,
    ratio: float = 2000.0,
    n_gas: int = 40,
    n_rock: int = 40,
    layers: int = 6,
    dx: float = 0.01,
    E: float = 50e9,
    nu: float = 0.25,
    rho: float = 2700.0,
    balanced: bool = True,
) -> Case:
    """A gas/rock interface in a uniaxial strip (2D, symmetry planes all round): gas at
    p_gas for x < 0, rock for x > 0 with density ratio ``ratio``. ``balanced``: the rock
    starts compressed to the same pressure (an interface at rest must stay at rest);
    otherwise the rock starts unstressed and the gas pushes it."""
    L_gas, L_rock = n_gas * dx, n_rock * dx
    x = lattice([-L_gas, 0.0], [L_rock, layers * dx], dx)
    gas = x[:, 0] < 0.0
    rho_gas = rho / ratio
    gamma = 1.4
    K = E / (3 * (1 - 2 * nu))
    rho_rock = rho * (1.0 + p_gas / K) if balanced else rho
    dens = np.where(gas, rho_gas, rho_rock)
    e = np.where(gas, p_gas / ((gamma - 1.0) * rho_gas), 0.0)
    st = make_state(x, dx, dens, mat=np.where(gas, 1, 0), e=e)
    mats = [
        elastic_material(E, nu, rho, "rock"),
        SolverMaterial("gas", IdealGasEOS(rho0=rho_gas, gamma=gamma)),
    ]
    cfg = SPHConfig(symmetry=[(1, 0.0), (1, layers * dx), (0, -L_gas), (0, L_rock)])
    return Case(
        st,
        mats,
        cfg,
        {
            "p_gas": p_gas,
            "c_p": p_wave_speed(E, nu, rho),
            "c_gas": math.sqrt(gamma * p_gas / rho_gas),
            "dx": dx,
        },
    )


def front_speed(case: Case, axis: int = 0, level_frac: float = 0.25):
    """Speed of a velocity front between the two probes of a strip or column set-up
    (``meta``: ``probes``, ``v0``, ``t_end`` and the probes' coordinates along ``axis``,
    ``probe_x`` or ``probe_z``): the times at which the probes' velocity along ``axis``
    first passes ``level_frac``·v0 (linear between steps), their distance over the time
    between. The case is marched through the run loop's guarded step; returns (speed,
    the SPH system at the end)."""
    from rockblast.run.step import march

    sim = case.simulation()
    sph = sim.system("sph")
    ids = np.asarray(case.meta["probes"])
    hist, ts = [], []

    def after(_sim, _k):
        hist.append(sph.fields()["v"][ids, axis])
        ts.append(sph.time)

    march(sim, case.meta["t_end"], after)
    hist, ts = np.array(hist), np.array(ts)
    lvl = level_frac * case.meta["v0"]
    th = []
    for j in range(2):
        k = np.nonzero(hist[:, j] > lvl)[0][0]
        th.append(np.interp(lvl, hist[k - 1 : k + 1, j], ts[k - 1 : k + 1]))
    at = case.meta["probe_x"] if "probe_x" in case.meta else case.meta["probe_z"]
    return (at[1] - at[0]) / (th[1] - th[0]), sph
