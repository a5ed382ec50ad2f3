"""A cylindrical cavity loaded by a prescribed wall-pressure pulse (2D plane strain).

The test bed for the question of docs/rht.md "Confined cylindrical charge": does the
decay exponent α of the peak radial stress, σ_r,peak = P (r/a)^(−α), depend on how long
the load lasts compared with the wave's travel time? Cui, Liu, Xie & Qian (2023,
published-cases.md §4) verify their α = 2 ± λ law with a slow pulse; the confined JWL charge is a
fast, sustained load.

Set-up (Cui's verification model as far as published-cases.md gives it): quarter plane with
symmetry planes x = 0 and y = 0, an empty cavity r < a whose wall carries the borehole
pressure P(t) = (Pm/2)(1 − cos 2πt/ΔT) for 0 ≤ t ≤ ΔT (Cui: Pm = 4 GPa, ΔT = 10 ms;
``empirical.stresses.half_sine_pressure``), Lysmer–Kuhlemeyer dashpots on x = L and
y = L (``verification.viscous_outer_edges``), a = 14.3 cm, ν = 0.188, model 10 m × 10 m
(L = 5 m). The rock is linear elastic with E = 51 GPa, the "effective modulus" of Cui's
hard sandstone (a PFC contact modulus, taken here as Young's modulus for want of the
assembly's), and ρ = 2600 kg/m³ (published-cases.md gives no density; an ordinary sandstone value).
Optionally the rock is a library material (e.g. the RHT set ``el_aljibe_rock``); its own
K and G then set the reference constants.

The wall traction is the existing borehole-pressure path: a
:class:`rockblast.assembly.wall.BoreholeWall` whose faces are the lattice faces between
cavity cells and rock cells (the staircase of wall.py: face normals along the axes, so
the force on any stretch of wall is p times its projected length, as for the round hole)
and a :class:`rockblast.sph.borehole.BoreholeLoad` with ``history`` = the pulse, attached
to the solver's ``loads`` by :meth:`Case.solver`; the case runs with
:func:`rockblast.verification.confined.run_confined`.

Static reference (Lamé 1852; e.g. Timoshenko & Goodier, Theory of Elasticity, §28): a
hole of radius a in an infinite elastic plane under internal pressure P has
σ_r = −P (a/r)², σ_θ = +P (a/r)² (tension positive), α = 2 exactly. Where the pulse is
long compared with the travel time to the ring (r ≪ c_p ΔT) the rock is loaded
quasi-statically and should follow it; a short pulse (ΔT ~ a/c_p) launches a cylindrical
wave whose peak decays more slowly.

Numerics, measured (validation/attenuation_pulse.py):

* Artificial stress is off by default (``artificial_stress``). Under the sustained hoop
  tension of a slow pulse it seeds lattice-scale noise: at the quasi-static peak
  (ΔT = 10 ms, dx = a/8, L = 10a) the ring scatter of σ_r was 30–110 % of Lamé with it
  and 10–19 % without, and ring medians off by up to 70 % (without: ≤ 7 % at 1.5–3a).
* Linear-elastic runs use Pm = 100 MPa (``ELASTIC_PEAK``). Linear elasticity makes α and
  all ratios to Lamé independent of Pm, but Cui's 4 GPa would put a 4 GPa hoop tension
  (8 % strain) on elastic rock: the run then goes unstable (tensile instability, with or
  without artificial stress); already at 0.4–1 GPa rings read 1.2–1.6× Lamé.
* The rings next to the wall read high: 2.1× Lamé two spacings out at a/4, 1.7× at a/8
  (:func:`clear_of_wall`); beyond, dx = a/4 reads ~15–20 % above Lamé at every radius
  (a/6: 2–9 %, a/8: ±10 %), which shifts P, not α.

* An RHT rock loaded far above its tensile strength (kalatongke_ore at Pm = 50 MPa) does
  not follow Lamé: bands at the tensile pressure limit split it into wedges and the rings
  read 4–6 × Lamé, 1.1–1.4 × the cracked zone's P a/r (:func:`cracked_zone_radial`;
  docs/rht.md).

Outer boundary in the quasi-static regime: dashpots have no static stiffness; their
traction ρ c_p v follows the edge velocity, i.e. dP/dt. With Cui's ratio ΔT c_p/L ≈ 9
(ΔT = 10 ms, L = 5 m) that is nearly enough: the outer rings (0.6–0.9L) peak a little
early (3.8 ms at 0.9L against ΔT/2 = 5 ms) at 1.02–1.06 Pm (a/r)², against 1.12–1.22 for
the inner rings at the same dx = a/4, an edge effect of ~10 % that moves α from 2.04
(r ≤ L/2) to 2.07 (all rings). For a much slower pulse
(ΔT c_p/L ≈ 32: L = 10a, ΔT = 10 ms) the edge acts nearly free and the model follows the
thick cylinder with a free outer edge, σ_r = −P a²/(R² − a²)(R²/r² − 1) (Lamé;
:func:`thick_cylinder_radial`): the ring at 0.8L falls to 0.65 of Lamé and α over
r ≤ L/2 rises to 2.26 (a/6; 2.20 at a/8), over all rings to 2.40. No boundary with static
stiffness (spring + dashpot) exists in the solver; none is needed at Cui's ratio. The
analysis fits α over r ≤ L/2 as well as over all rings.
"""

from __future__ import annotations

import math
from functools import partial

import numpy as np

from rockblast.analysis.crush import peak_compression
from rockblast.assembly.wall import BoreholeWall
from rockblast.empirical.stresses import half_sine_pressure, kirsch
from rockblast.materials.library import get_material
from rockblast.materials.table import MaterialTable
from rockblast.sph.borehole import BoreholeLoad
from rockblast.sph.solver import SPHConfig
from rockblast.verification.confined import ring_probes, rock_elastic_constants
from rockblast.verification.setups import (
    Case,
    elastic_material,
    lattice,
    make_state,
    p_wave_speed,
    viscous_outer_edges,
)

CUI_HOLE_RADIUS = 0.143  # m (published-cases.md §4)
CUI_E, CUI_NU, CUI_RHO = 51e9, 0.188, 2600.0
CUI_PEAK, CUI_PERIOD = 4e9, 10e-3
ELASTIC_PEAK = 100e6  # Pa: default Pm for linear-elastic rock (module docstring)
NEAR_RINGS = (1.5, 2.0, 3.0, 4.0)  # r/a
RING_STEP = 0.5  # m, Cui's measuring circles
WALL_LAYER = 4.5  # spacings next to the wall left out of the fits (clear_of_wall)


def lame_radial(r, a, pressure):
    """Radial stress around a pressurised hole in an infinite elastic plane (Lamé):
    σ_r = −P (a/r)² (tension positive): ``empirical.stresses.kirsch`` without far-field
    stress."""
    return -kirsch(r, 0.0, a, 0.0, 0.0, pressure)[0]


def thick_cylinder_radial(r, a, R, pressure):
    """Radial stress in a thick cylinder a ≤ r ≤ R, pressure P inside, free outside
    (Lamé): σ_r = −P a²/(R² − a²) (R²/r² − 1) (tension positive)."""
    r = np.asarray(r, float)
    return -np.asarray(pressure, float) * a**2 / (R**2 - a**2) * (R**2 / r**2 - 1.0)


def cracked_zone_radial(r, a, pressure):
    """Radial stress (tension positive) in a radially cracked zone around a hole under
    internal pressure P: the wedges between the cracks carry no hoop stress (σ_θ = 0), so
    equilibrium d(r σ_r)/dr = σ_θ gives σ_r = −P a/r (Kutter & Fairhurst 1971, Int. J.
    Rock Mech. Min. Sci. 8:181). The reference for a rock whose tensile strength is far
    below the Lamé hoop stress P(a/r)² out to the rings: it decays as 1/r, not 1/r²."""
    return -pressure * a / np.asarray(r, float)


def circular_cavity_wall(x, dx, cavity) -> BoreholeWall:
    """Wall faces of the cavity r < a on a cell-centred lattice of spacing dx starting at
    the origin: every face shared by a cavity cell and a rock cell, normal from the cavity
    into the rock particle, length dx (2D, per unit thickness). ``cavity`` marks the
    cavity cells among ``x``; the returned particle rows index the rock particles in
    ``x[~cavity]`` order (their ids once the cavity is removed). Faces across the symmetry
    planes join a cell to its own mirror image and are never walls."""
    ij = np.floor(x / dx).astype(np.int64)
    n = int(ij.max()) + 2
    grid = np.full((n, n), -1, np.int64)  # rock row of each cell, −1: cavity or outside
    rock = ~cavity
    grid[ij[rock, 0], ij[rock, 1]] = np.arange(int(rock.sum()))
    cav_ij = ij[cavity]
    rows, normals = [], []
    for step in ((1, 0), (-1, 0), (0, 1), (0, -1)):
        nb = cav_ij + np.array(step)
        inside = (nb >= 0).all(axis=1)
        nb = nb[inside]
        hit = grid[nb[:, 0], nb[:, 1]]
        hit = hit[hit >= 0]
        rows.append(hit)
        normals.append(np.tile(np.array(step, float), (hit.size, 1)))
    rows = np.concatenate(rows)
    normals = np.concatenate(normals)
    volume = float(cavity.sum()) * dx**2
    return BoreholeWall(
        particle=rows,
        normal=normals,
        area=np.full(rows.size, dx),
        depth=np.zeros(rows.size),
        t_light=np.zeros(rows.size),
        hole=np.zeros(rows.size, np.int64),
        cavity_volume=np.array([volume]),
        charge_volume=np.array([volume]),
    )


def default_rings(a, extent, dx):
    """r (m) of the probe rings: r/a = 1.5, 2, 3, 4 and Cui's circles every 0.5 m, all
    at least 3 spacings inside the outer edge."""
    near = [q * a for q in NEAR_RINGS]
    far = list(np.arange(RING_STEP, extent, RING_STEP))
    return sorted({round(float(r), 6) for r in near + far if r < extent - 3 * dx})


def pulse_cavity(
    a: float = CUI_HOLE_RADIUS,
    dx: float | None = None,
    extent: float = 5.0,
    E: float = CUI_E,
    nu: float = CUI_NU,
    rho: float = CUI_RHO,
    peak: float = ELASTIC_PEAK,
    period: float = CUI_PERIOD,
    rock=None,
    rings=None,
    t_end: float | None = None,
    artificial_stress: bool = False,
) -> Case:
    """The pulse-loaded cavity (module docstring). ``dx`` defaults to a/4; ``extent`` is
    the quarter model's side L (m); ``peak`` Pm (Pa) and ``period`` ΔT (s) of the
    half-cosine pulse; ``rock`` a library material name or a Material with an RHT-style
    EOS (A1 = K; default: linear elastic E, ν, ρ);
    ``rings`` radii (m) of the probe rings (default :func:`default_rings`).

    ``t_end`` defaults to ΔT + (r_max − a)/c_p: the load is over and its last signal has
    reached the outermost ring, so every ring's peak lies in the run.
    meta: a, dx, extent, peak, period, c_p, c_s, E, nu, rho, rock, probes {r (m): ids},
    t_end, wall_faces, n_particles.
    """
    dx = a / 4.0 if dx is None else float(dx)
    if extent <= 4.0 * a:
        raise ValueError("extent must be well beyond the hole radius")
    x = lattice([0.0, 0.0], [extent, extent], dx)
    cavity = np.hypot(x[:, 0], x[:, 1]) < a
    wall = circular_cavity_wall(x, dx, cavity)
    x = x[~cavity]
    if rock is None:
        mats = [elastic_material(E, nu, rho, "rock")]
        name = "elastic"
    else:
        mat = get_material(rock) if isinstance(rock, str) else rock
        el = rock_elastic_constants(mat)
        E, nu, rho = el["E"], el["nu"], el["rho"]
        mats = [mat]
        name = mat.name
    nsv = MaterialTable(mats).nsv
    st = make_state(x, dx, rho, nsv=nsv)
    viscous_outer_edges(st, extent, dx)
    history = partial(half_sine_pressure, peak=peak, period=period)
    load = BoreholeLoad(wall, None, st.x[wall.particle], dx, history=history)
    cp = p_wave_speed(E, nu, rho)
    cs = math.sqrt(E / (2.0 * (1.0 + nu)) / rho)
    radii = default_rings(a, extent, dx) if rings is None else [float(r) for r in rings]
    rock_mask = np.ones(st.n, bool)
    probes = {r: ring_probes(st, r, dx, rock_mask) for r in radii}
    probes = {r: ids for r, ids in probes.items() if ids.size}
    if t_end is None:
        t_end = period + (max(probes) - a) / cp
    meta = {
        "a": a,
        "dx": dx,
        "extent": extent,
        "peak": peak,
        "period": period,
        "c_p": cp,
        "c_s": cs,
        "E": E,
        "nu": nu,
        "rho": rho,
        "rock": name,
        "probes": probes,
        "t_end": float(t_end),
        "wall_faces": len(wall),
        "n_particles": st.n,
    }
    cfg = SPHConfig(symmetry=[(0, 0.0), (1, 0.0)], artificial_stress=artificial_stress)
    return Case(st, mats, cfg, meta, loads=[load])


def peak_rows(case: Case, times, hist):
    """Per ring: r (m), r/a, peak compression −σ_rr (largest over time, median over the
    ring: the definition of docs/rht.md), the peak of the ring-mean −σ_rr history, the time
    of the peak (median over the ring), the Lamé value P(t_peak)(a/r)² at that time, the
    same with the pulse's maximum Pm, and the free-edge thick-cylinder value (R = L) at
    t_peak."""
    m = case.meta
    a, L = m["a"], m["extent"]
    out = []
    for r in sorted(hist):
        comp = -hist[r]
        k = np.argmax(comp, axis=0)
        t_pk = float(np.median(times[k]))
        p_t = float(half_sine_pressure(t_pk, m["peak"], m["period"]))
        out.append(
            {
                "r": r,
                "r_a": r / a,
                "peak": peak_compression(hist[r]),
                "peak_mean": float(comp.mean(axis=1).max()),
                "t_peak": t_pk,
                "lame": float(-lame_radial(r, a, p_t)),
                "lame_max": float(-lame_radial(r, a, m["peak"])),
                "thick": float(-thick_cylinder_radial(r, a, L, p_t)),
            }
        )
    return out


def clear_of_wall(case: Case, r) -> bool:
    """Whether a ring at r lies outside the layer next to the loaded wall where the SPH
    stress is off: the wall particles' kernels lack the cavity side, and the traction acts
    on single particles of the staircase. Measured (slow pulse, quasi-static peak, ring
    median over Lamé): a/4: 2.1 at 1.5a (2 spacings out), 1.2 at 2a (4), 1.0 at 2.5a;
    a/8: 1.7 at 1.25a (2), 1.07 at 1.5a (4). Rings closer than 4.5 spacings are left out
    of the fits."""
    m = case.meta
    return r - m["a"] >= WALL_LAYER * m["dx"]
