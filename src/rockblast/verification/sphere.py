"""A pressurised spherical cavity in an elastic body (3D), and its closed-form references.

Set-up (the 3D twin of :func:`rockblast.verification.setups.pressurised_cavity`, loaded
the same way): an octant of an elastic cube 0 ≤ x, y, z ≤ L (or of a ball r < L) with
mirror planes x = 0, y = 0, z = 0, a spherical cavity r < a filled with ideal gas at p0
(density ratio rock/gas ρ/ρ_gas = 2000), Lysmer–Kuhlemeyer dashpots on the outer faces
(:func:`viscous_faces`) or surface (:func:`viscous_sphere`). ``full_z=True`` builds the
same body doubled across z = 0 (−L ≤ z ≤ L, no mirror there, dashpots on z = −L too):
the reference for the mirror planes.

The gas at p0 against unstressed rock is a step pressure on the wall (the gas pressure
falls by ρ_gas c_gas v_wall ~ 4 kPa, 0.04 % of p0, as the wall moves). Its exact
response in an infinite body is Sharpe's (1942, Geophysics 7:144; e.g. Graff, Wave
Motion in Elastic Solids, §5.4): with τ = t − (r − a)/c_p, α = 2c_s²/(a c_p),
ω = (2c_s/a)√(1 − c_s²/c_p²),

    u(r, t) = p0 a³/(4G r²) [1 − e^(−ατ)(cos ωτ + (α/ω) sin ωτ)]
              + p0 a³/(4G c_p r) (α² + ω²)/ω e^(−ατ) sin ωτ       (τ > 0; else 0)

(:func:`sharpe_displacement`; stresses :func:`sharpe_stresses`). The transient is
radiation-damped at the rate α (for ν = 0.25, α = (2/3) c_p/a): a few a/c_p after the
front has passed, the field is the static one of Lamé (1852; Timoshenko & Goodier,
Theory of Elasticity, §137) for an infinite body,

    σ_r = −p0 (a/r)³,   σ_θ = σ_φ = +p0/2 (a/r)³        (tension positive)

(:func:`lame_sphere`). ``meta["t_read"]`` is such a time (Sharpe within 2 % of Lamé at
the read radii), but in a model of a few a the waves reflected by the outer boundary are
back before it (dashpots absorb a normally incident wave only), so the check
(tests/test_sph_3d.py) is quasi-static instead: with ``outer="sphere"`` (r < b, dashpots
on the spherical surface) the dashpots absorb the outgoing wave and carry no static
traction, and the field settles on the thick shell with a free outer radius b,

    σ_r = −p0 a³ (b³ − r³)/(r³ (b³ − a³)),   σ_θ = p0 a³ (b³ + 2r³)/(2r³ (b³ − a³))

(:func:`thick_sphere`; ``dim=2``: the plane-strain quarter with a cylindrical cavity and
:func:`thick_cylinder`). Measured against it, docs/sph.md: the field has the shell's
shape for a cavity a + ~0.4Δx (:func:`effective_radius`), in 3D as in 2D.
"""

from __future__ import annotations

import math
from functools import partial

import numpy as np

from rockblast.assembly.wall import BoreholeWall
from rockblast.materials.eos.ideal_gas import IdealGasEOS
from rockblast.materials.table import SolverMaterial
from rockblast.simulation.case import Case
from rockblast.sph.borehole import BoreholeLoad
from rockblast.sph.solver import SPHConfig
from rockblast.sph.state import VISCOUS, ParticleState
from rockblast.verification.setups import (
    _nearest,
    elastic_material,
    lattice,
    make_state,
    p_wave_speed,
)

GAMMA_GAS = 1.4


def lame_sphere(p0: float, a: float, r):
    """Static stresses around a spherical cavity of radius a under internal pressure p0 in
    an infinite elastic body (Lamé 1852): σ_r = −p0 (a/r)³, σ_θ = σ_φ = +p0/2 (a/r)³
    (tension positive). Returns (σ_r, σ_θ)."""
    q = p0 * (a / np.asarray(r, dtype=float)) ** 3
    return -q, 0.5 * q


def thick_sphere(p0: float, a: float, b: float, r):
    """Static stresses in a thick spherical shell a ≤ r ≤ b under internal pressure p0 with
    a free outer surface (Lamé 1852; Timoshenko & Goodier §137):
    σ_r = −p0 a³ (b³ − r³)/(r³ (b³ − a³)), σ_θ = σ_φ = p0 a³ (b³ + 2r³)/(2r³ (b³ − a³)).
    Returns (σ_r, σ_θ); b → ∞ gives :func:`lame_sphere`."""
    r = np.asarray(r, dtype=float)
    k = p0 * a**3 / (r**3 * (b**3 - a**3))
    return -k * (b**3 - r**3), 0.5 * k * (b**3 + 2.0 * r**3)


def thick_cylinder(p0: float, a: float, b: float, r):
    """Plane-strain thick cylinder a ≤ r ≤ b under internal pressure p0, free outer
    surface (Lamé 1852; Timoshenko & Goodier §28): σ_r = −p0 a² (b²/r² − 1)/(b² − a²),
    σ_θ = p0 a² (b²/r² + 1)/(b² − a²). Returns (σ_r, σ_θ)."""
    r = np.asarray(r, dtype=float)
    k = p0 * a**2 / (b**2 - a**2)
    return -k * (b**2 / r**2 - 1.0), k * (b**2 / r**2 + 1.0)


def shell_solution(p0: float, a: float, b: float, r, dim: int = 3):
    """The free thick shell of the dimension: :func:`thick_sphere` (3) or
    :func:`thick_cylinder` (2)."""
    return (thick_sphere if dim == 3 else thick_cylinder)(p0, a, b, r)


def effective_radius(srr, stt, r, p0: float, a: float, b: float, dim: int = 3) -> float:
    """Cavity radius a′ whose free thick shell (radius b, pressure p0) fits the measured
    σ_r and σ_θ at radii r best (least squares of the relative errors, searched over
    0.7a–1.5a in steps of 10⁻⁴ a)."""
    srr, stt = np.asarray(srr, float), np.asarray(stt, float)
    best, err = a, np.inf
    for ae in a * np.arange(0.7, 1.5, 1e-4):
        tr, tt = shell_solution(p0, ae, b, r, dim)
        e = float(((srr / tr - 1.0) ** 2).sum() + ((stt / tt - 1.0) ** 2).sum())
        if e < err:
            best, err = float(ae), e
    return best


def sharpe_displacement(r, t, p0: float, a: float, c_p: float, c_s: float, G: float):
    """Radial displacement u(r, t) (m) of an infinite elastic body around a spherical cavity
    of radius a whose wall carries a step pressure p0 from t = 0 (Sharpe 1942): see the
    module docstring; zero ahead of the front, τ = t − (r − a)/c_p ≤ 0."""
    r = np.asarray(r, dtype=float)
    tau = np.maximum(t - (r - a) / c_p, 0.0)
    alpha = 2.0 * c_s**2 / (a * c_p)
    omega = (2.0 * c_s / a) * math.sqrt(1.0 - c_s**2 / c_p**2)
    damp = np.exp(-alpha * tau)
    static = p0 * a**3 / (4.0 * G * r**2)
    near = static * (1.0 - damp * (np.cos(omega * tau) + alpha / omega * np.sin(omega * tau)))
    wave = p0 * a**3 / (4.0 * G * c_p * r) * (alpha**2 + omega**2) / omega * damp
    return near + wave * np.sin(omega * tau)


def sharpe_stresses(r, t, p0, a, c_p, c_s, G, rho):
    """(σ_r, σ_θ) of Sharpe's solution from u: σ_r = (λ + 2G) ∂u/∂r + 2λ u/r,
    σ_θ = λ ∂u/∂r + 2(λ + G) u/r with λ = ρ c_p² − 2G (∂u/∂r by central differences,
    step 10⁻⁶ a)."""
    r = np.asarray(r, dtype=float)
    lam = rho * c_p**2 - 2.0 * G
    d = 1e-6 * a
    u = sharpe_displacement(r, t, p0, a, c_p, c_s, G)
    dudr = (
        sharpe_displacement(r + d, t, p0, a, c_p, c_s, G)
        - sharpe_displacement(r - d, t, p0, a, c_p, c_s, G)
    ) / (2.0 * d)
    return (lam + 2.0 * G) * dudr + 2.0 * lam * u / r, lam * dudr + 2.0 * (lam + G) * u / r


def viscous_faces(st: ParticleState, faces, dx: float) -> None:
    """Lysmer–Kuhlemeyer dashpots on the outer layer of particles of the given faces, any
    dimension. ``faces``: (axis, coordinate, sign) with sign +1 for a face at the top of
    the axis, −1 at the bottom; the layer is the particles within dx of the coordinate.
    A particle on k faces (an edge or corner) gets the normal Σe/|Σe| and the area
    |Σe| dx^(dim−1) = √k dx^(dim−1) (in 2D the diagonal corner of
    :func:`rockblast.verification.setups.viscous_outer_edges`)."""
    total = np.zeros_like(st.x)
    for axis, coord, sign in faces:
        on = np.abs(st.x[:, axis] - coord) < dx
        total[on, axis] += float(sign)
    norm = np.sqrt((total**2).sum(axis=1))
    on = norm > 0.0
    st.flags[on] |= VISCOUS
    st.bnormal[on] = total[on] / norm[on, None]
    st.barea[on] = norm[on] * dx ** (st.dim - 1)


def viscous_sphere(st: ParticleState, radius: float, dx: float, area: float) -> None:
    """Lysmer–Kuhlemeyer dashpots on a spherical (2D: circular) outer surface r = radius
    about the origin: the particles with r > radius − dx, outward radial normals, each
    with an equal share of ``area``, the part of the surface the body holds (m², or m
    per unit thickness in 2D)."""
    r = np.sqrt((st.x**2).sum(1))
    on = r > radius - dx
    st.flags[on] |= VISCOUS
    st.bnormal[on] = st.x[on] / r[on, None]
    st.barea[on] = area / int(on.sum())


def _step(t, p0):
    """Wall pressure p0 from t = 0 on (a step)."""
    return np.full_like(np.asarray(t, dtype=float), p0)


def cavity_wall(x, dx: float, cavity) -> BoreholeWall:
    """Wall faces of a cavity on a cell-centred lattice of spacing dx, any dimension: every
    face shared by a cavity cell and a rock cell, unit normal along the axis from the
    cavity into the rock particle, area dx^(dim−1). ``cavity`` marks the cavity cells
    among ``x``; the particle rows index ``x[~cavity]`` (the ids once the cavity is
    removed). Faces across a mirror plane join a cell to its own image and are never
    walls (the 2D form is :func:`rockblast.verification.pulse_cavity.circular_cavity_wall`).
    The staircase carries p times the projected area on any stretch of wall, so the
    total load on the sphere's octant is that of the round cavity."""
    x = np.asarray(x, float)
    dim = x.shape[1]
    key = {tuple(k): i for i, k in enumerate(np.floor(x[~cavity] / dx).astype(np.int64))}
    cav = np.floor(x[cavity] / dx).astype(np.int64)
    rows, normals = [], []
    for axis in range(dim):
        for sign in (1, -1):
            e = np.zeros(dim, np.int64)
            e[axis] = sign
            for c in cav + e:
                row = key.get(tuple(c))
                if row is not None:
                    rows.append(row)
                    normals.append(e.astype(float))
    rows = np.asarray(rows, np.int64)
    volume = float(np.count_nonzero(cavity)) * dx**dim
    return BoreholeWall(
        particle=rows,
        normal=np.asarray(normals, float).reshape(-1, dim),
        area=np.full(rows.size, dx ** (dim - 1)),
        depth=np.zeros(rows.size),
        t_light=np.zeros(rows.size),
        hole=np.zeros(rows.size, np.int64),
        cavity_volume=np.array([volume]),
        charge_volume=np.array([volume]),
    )


def pressurised_sphere(
    a: float = 0.1,
    extent: float = 0.4,
    dx: float = 0.1 / 6,
    p0: float = 10e6,
    E: float = 50e9,
    nu: float = 0.25,
    rho: float = 2700.0,
    ratio: float = 2000.0,
    full_z: bool = False,
    read_radii=(1.5, 2.0),
    outer: str = "cube",
    loading: str = "gas",
    artificial_stress: bool = True,
    dim: int = 3,
    axisymmetric: bool = False,
) -> Case:
    """Octant (``full_z``: half) of an elastic body with a spherical cavity at p0 (module
    docstring); ``dim=2``: the plane-strain twin, a quarter with a cylindrical cavity.
    ``outer``: "cube" (0 ≤ x_k ≤ extent, dashpot faces) or "sphere" (r < extent, dashpot
    surface); ``loading``: "gas" (the cavity filled with ideal gas at p0, density ratio
    ``ratio``) or "wall" (the cavity empty, a step pressure p0 on its staircase faces,
    :func:`cavity_wall`). ``axisymmetric``: the same sphere (dim = 3) as a quarter of
    its meridian plane (r, z) = (x, y) ≥ 0 with the axis and z = 0 mirrors (a quarter
    disc for "sphere", a cylinder's quarter section for "cube"), masses per radian ρ r
    Δx², gas loading (the borehole load has no axisymmetric form yet); its dashpot
    lengths are in-plane, the solver takes the ring's r·barea. ``meta``: a, p0, c_p, c_s,
    G, rho, extent, dx, the read radii (in units of a), ``t_read``, ``t_reflect``,
    ``probe`` (the particle nearest the diagonal point at 1.5a, for peak-velocity
    comparisons) and ``axisymmetric``."""
    if dim not in (2, 3):
        raise ValueError(f"dim must be 2 or 3, not {dim}")
    if full_z and dim != 3:
        raise ValueError("full_z needs dim = 3")
    if axisymmetric and (dim != 3 or full_z or loading != "gas"):
        raise ValueError("axisymmetric is the sphere (dim = 3, no full_z) with gas loading")
    if outer not in ("cube", "sphere"):
        raise ValueError(f"outer must be 'cube' or 'sphere', not {outer!r}")
    if loading not in ("gas", "wall"):
        raise ValueError(f"loading must be 'gas' or 'wall', not {loading!r}")
    space = 2 if axisymmetric else dim  # the state's dimension
    lo = [0.0] * space
    if full_z:
        lo[2] = -extent
    x = lattice(lo, [extent] * space, dx)
    r = np.sqrt((x**2).sum(1))
    if outer == "sphere":
        x, r = x[r < extent], r[r < extent]
    loads = []
    if loading == "wall":
        wall = cavity_wall(x, dx, r < a)
        x, r = x[r >= a], r[r >= a]
    gas = r < a
    rho_gas = rho / ratio
    e = np.where(gas, p0 / ((GAMMA_GAS - 1.0) * rho_gas), 0.0)
    st = make_state(x, dx, np.where(gas, rho_gas, rho), mat=np.where(gas, 1, 0), e=e)
    if axisymmetric:
        st.mass *= st.x[:, 0]  # rings: mass per radian ρ r Δx² (sph.axisymmetric)
    if outer == "sphere":
        # the body's share of the sphere's surface: an octant (1/8 of 4πb²), a half-space
        # quarter (1/4), in 2D a quarter of the circle (2πb/4)
        area = 4.0 * math.pi * extent**2 * (0.25 if full_z else 0.125)
        # axisymmetric: the in-plane quarter circle, the solver takes r·barea per radian
        viscous_sphere(st, extent, dx, area if space == 3 else 0.5 * math.pi * extent)
    else:
        faces = [(k, extent, 1) for k in range(space)]
        if full_z:
            faces.append((2, -extent, -1))
        viscous_faces(st, faces, dx)
    mats = [elastic_material(E, nu, rho, "rock")]
    if loading == "wall":
        history = partial(_step, p0=p0)
        loads.append(BoreholeLoad(wall, None, st.x[wall.particle], dx, history=history))
    else:
        mats.append(SolverMaterial("gas", IdealGasEOS(rho0=rho_gas, gamma=GAMMA_GAS)))
    mirrors = [(k, 0.0) for k in range(space) if not (full_z and k == 2)]
    c_p = p_wave_speed(E, nu, rho)
    G = E / (2.0 * (1.0 + nu))
    c_s = math.sqrt(G / rho)
    r_far = max(read_radii) * a
    # the front reaches the outer read radius at (r_far − a)/c_p; Sharpe's transient there
    # falls as e^(−α τ): τ = 8 a/c_p puts it within 2 % of Lamé for ν = 0.25 (checked by
    # the test against sharpe_stresses). A reflection off a face at distance L comes back
    # to radius r no sooner than (2L − a − r)/c_p.
    t_read = (r_far - a) / c_p + 8.0 * a / c_p
    probe = _nearest(st, np.full(space, 1.5 * a / math.sqrt(space)))
    meta = {
        "a": a,
        "p0": p0,
        "c_p": c_p,
        "c_s": c_s,
        "G": G,
        "rho": rho,
        "extent": extent,
        "dx": dx,
        "read_radii": tuple(read_radii),
        "t_read": t_read,
        "t_reflect": (2.0 * extent - a - r_far) / c_p,
        "probe": probe,
        "axisymmetric": axisymmetric,
    }
    cfg = SPHConfig(
        symmetry=mirrors, artificial_stress=artificial_stress, axisymmetric=axisymmetric
    )
    return Case(st, mats, cfg, meta, loads=loads)


def radial_hoop(x, stress, axisymmetric: bool = False):
    """Radial and hoop stress (σ_r, σ_θ) about the origin of Voigt stresses (xx, yy, zz,
    xy, yz, zx) at points x (N, dim): σ_r = r̂·σ·r̂; σ_θ = (tr σ − σ_r)/2 in 3D (the mean
    of the two hoop stresses), σ_xx + σ_yy − σ_r in 2D (the in-plane hoop stress).
    ``axisymmetric``: x in the meridian plane (r, z), the zz slot σ_θθ: the 3D form (the
    mean of the meridional hoop stress and σ_θθ)."""
    dim = x.shape[1]
    n = x / np.sqrt((x**2).sum(1))[:, None]
    s = stress
    pairs = [(0, 0, 0), (1, 1, 1), (2, 2, 2), (3, 0, 1), (4, 1, 2), (5, 2, 0)]
    srr = np.zeros(len(x))
    for k, i, j in pairs:
        if i < dim and j < dim:
            srr += (1.0 if i == j else 2.0) * s[:, k] * n[:, i] * n[:, j]
    if dim == 3 or axisymmetric:
        return srr, 0.5 * (s[:, 0] + s[:, 1] + s[:, 2] - srr)
    return srr, s[:, 0] + s[:, 1] - srr


def shell_medians(fields, a: float, radii, half_width: float = 0.05, axisymmetric=False):
    """Medians of σ_r and σ_θ over the rock particles with |r/a − ρ_k| < half_width for each
    ρ_k in ``radii``: lists (σ_r, σ_θ), one value per radius (``axisymmetric``: see
    :func:`radial_hoop`)."""
    x, rock = fields["x"], fields["material"] == 0
    r = np.sqrt((x**2).sum(1))
    srr, stt = radial_hoop(x, fields["stress"], axisymmetric)
    out_r, out_t = [], []
    for rr in radii:
        sel = rock & (np.abs(r / a - rr) < half_width)
        out_r.append(float(np.median(srr[sel])))
        out_t.append(float(np.median(stt[sel])))
    return out_r, out_t


def run_pressurised_sphere(case: Case, t_end: float | None = None, every: int = 5) -> dict:
    """March the case (the one run loop, :func:`rockblast.run.step.march`) to ``t_end``
    (default ``meta["t_read"]``), recording every ``every`` steps the shell medians of σ_r
    and σ_θ at the read radii and every step the probe's radial velocity. Returns
    ``t`` (s), ``srr`` and ``stt`` (steps × radii, Pa), ``probe_t`` and ``probe_vr``, the
    final ``fields`` and ``steps``."""
    from rockblast.run.step import march

    m = case.meta
    sim = case.simulation()
    sph = sim.system("sph")
    radii = m["read_radii"]
    probe = m["probe"]
    axi = bool(m.get("axisymmetric", False))
    rec = {"t": [], "srr": [], "stt": [], "probe_t": [], "probe_vr": []}

    def after_step(_sim, k):
        st = sph.state
        i = int(np.nonzero(st.id == probe)[0][0])
        rhat = st.x[i] / math.sqrt(float((st.x[i] ** 2).sum()))
        rec["probe_t"].append(sph.time)
        rec["probe_vr"].append(float(st.v[i] @ rhat))
        if k % every == 0:
            sr, stt = shell_medians(sph.fields(), m["a"], radii, axisymmetric=axi)
            rec["t"].append(sph.time)
            rec["srr"].append(sr)
            rec["stt"].append(stt)

    steps = march(sim, m["t_read"] if t_end is None else t_end, after_step)
    out = {k: np.asarray(v) for k, v in rec.items()}
    out["fields"] = sph.fields()
    out["steps"] = steps
    return out
