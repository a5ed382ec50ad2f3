"""Confined cylindrical charge: one fully coupled hole in an infinite rock plane (2D).

Plane strain, quarter model: symmetry planes x = 0 and y = 0, Lysmer–Kuhlemeyer dashpots
on x = L and y = L (as :func:`rockblast.verification.setups.pressurised_cavity`). The hole
r < a holds the library explosive as JWL-products particles with programmed burn, lit
along the hole axis (the plane's origin) and burning outwards at D: the plane-strain view
of a charge initiated along its whole length, a diverging cylindrical detonation. Explicit
products (rather than a wall traction, sph/borehole.py) are affordable here because the
charge is a single hole resolved by ``per_radius`` particles across its radius.

Rock heterogeneity. A homogeneous continuum on a regular lattice damages as a smooth ring
(the hoop tension is the same at every angle), whereas rock splits into a few radial
cracks that start at its weakest grains. Following the statistical approach of Tang
(1997, Int. J. Rock Mech. Min. Sci. 34:249) and Weibull (1951), each rock particle gets a
strength factor k drawn from a Weibull distribution of shape m (homogeneity index) and
unit mean; the particles are grouped into ``classes`` quantile classes, each a copy of the
RHT set with fc scaled by the class mean of k. fc does not scale the whole RHT surface:
Y = fc·Y*(p/fc), so at a given pressure the compressive branch fc·A·p*^N scales as
about k^(1−N), the residual AF·p*^NF as k^(1−NF), the tensile strength ft*·fc as k, and
ε_f = D1(p* − p_t*)^D2 grows as p* = p/fc does, so the weak classes are also more ductile.
The heterogeneity therefore acts mainly through the tensile and low-pressure shear
strength, which is where radial cracks start. ``weibull_m=None`` keeps the rock homogeneous.

Reading time. The products never vent (plane strain, no stemming), so damage keeps
growing as long as the run goes on; everything is read at ``meta["t_read"]``, when the
outgoing P wave reaches r = ``read_radius``·a: t_read = a/D + (read_radius − 1) a/c_p
(detonation from the axis to the wall, then the P wave), with read_radius ≤ extent so that
no dashpot reflection has come back into the model by then.

Material ids: rock classes 0 … classes−1, explosive ``classes`` (``meta["explosive"]``).
"""

from __future__ import annotations

import dataclasses
import math
from typing import NamedTuple

import numpy as np

from rockblast.analysis import crush
from rockblast.empirical.borehole import coupled_wall_pressure, explosion_pressure
from rockblast.empirical.stresses import attenuation_exponent
from rockblast.materials.eos.jwl import ID as EOS_JWL
from rockblast.materials.eos.jwl import explosion_isentrope_C, isentrope_pressure
from rockblast.materials.library import get_material
from rockblast.materials.strength.rht import NSV_RHT
from rockblast.run.step import march
from rockblast.sph.solver import SPHConfig
from rockblast.verification.setups import (
    Case,
    elastic_material,
    lattice,
    make_state,
    viscous_outer_edges,
)

ROCK_SETS = {
    "el_aljibe": ("el_aljibe_rock", "el_aljibe_emulsion"),
    "kalatongke": ("kalatongke_ore", "kalatongke_explosive"),
}
PROBE_RADII = (1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 10.0, 12.0)


def rock_elastic_constants(material) -> dict:
    """Bulk modulus K = A1 (= T1, the EOS slope at μ = 0), shear G, and from them
    E = 9KG/(3K + G), ν = (3K − 2G)/(2(3K + G)), c_p = √((K + 4G/3)/ρ) (isotropic
    elasticity)."""
    K, G, rho = material.eos.A1, material.strength.shear_modulus, material.density
    return {
        "K": K,
        "G": G,
        "E": 9 * K * G / (3 * K + G),
        "nu": (3 * K - 2 * G) / (2 * (3 * K + G)),
        "c_p": math.sqrt((K + 4 * G / 3) / rho),
        "rho": rho,
    }


def weibull_classes(n: int, m: float, classes: int, seed: int):
    """Per-particle class index (n,) and class strength factors (classes,): k drawn from
    the Weibull law P(k) = 1 − exp(−(k/k0)^m) with k0 = 1/Γ(1 + 1/m) (unit mean), grouped
    into equal-count quantile classes whose factor is the class mean."""
    rng = np.random.default_rng(seed)
    k = rng.weibull(m, n) / math.gamma(1.0 + 1.0 / m)
    order = np.argsort(k, kind="stable")
    cls = np.empty(n, dtype=np.int64)
    cls[order] = np.arange(n) * classes // n
    factors = np.array([k[cls == c].mean() for c in range(classes)])
    return cls, factors


def _rock_variants(rock, factors):
    out = []
    for c, f in enumerate(factors):
        strength = dataclasses.replace(rock.strength, fc=rock.strength.fc * float(f))
        out.append(dataclasses.replace(rock, name=f"{rock.name}#{c}", strength=strength))
    return out


def ring_probes(state, radius, dx, rock):
    """Stable ids of the ``rock`` particles within ±dx/2 of r = ``radius`` and 10° clear
    of the symmetry planes (the radial stress there is that of the full plane)."""
    r = np.hypot(state.x[:, 0], state.x[:, 1])
    th = np.degrees(np.arctan2(state.x[:, 1], state.x[:, 0]))
    sel = rock & (np.abs(r - radius) <= 0.5 * dx) & (th > 10.0) & (th < 80.0)
    return state.id[sel].astype(np.int64)


def confined_charge(
    rock_set: str = "el_aljibe",
    hole_radius: float = 0.0445,
    per_radius: int = 8,
    extent: float = 15.0,
    weibull_m: float | None = 6.0,
    classes: int = 8,
    seed: int = 1,
    end_factor: float = 1.0,
    probe_radii=PROBE_RADII,
    elastic: bool = False,
    read_radius: float = 15.0,
    jitter: float = 0.0,
) -> Case:
    """The confined-charge case for ``rock_set`` ("el_aljibe" or "kalatongke").

    hole_radius a (default 44.5 mm, the El Aljibe 89 mm hole of published-cases.md §1; the
    Kalatongke paper gives no diameter, so the same is used and results are read in r/a),
    particle spacing a/per_radius, quarter square of side extent·a, reading time t_read
    (module docstring; read_radius ≤ extent), end time end_factor·t_read. ``elastic``: the
    rock is linear elastic with the RHT set's K and G (reference for the attenuation).
    meta: a, dx, extent_m, t_read, t_end, c_p, D, p_applied (the JWL explosion-state
    pressure), elastic constants, probes {r/a: stable ids; radii ≤ read_radius − 2 whose
    peak has passed by t_read}, explosive (its material id),
    rock and explosive names, Weibull m, seed, factors.
    """
    if not 1.0 < read_radius <= extent:
        raise ValueError(
            "read_radius must lie in (1, extent]: reflections from the "
            "dashpots would reach the model before t_read"
        )
    if not 0.0 <= jitter < 0.5:
        raise ValueError(
            "jitter must lie in [0, 0.5) spacings: larger offsets move "
            "particles across the symmetry planes and into each other's cells"
        )
    if rock_set not in ROCK_SETS:
        raise ValueError(f"rock_set must be one of {sorted(ROCK_SETS)}")
    rock_name, expl_name = ROCK_SETS[rock_set]
    rock, expl = get_material(rock_name), get_material(expl_name)
    a = float(hole_radius)
    dx = a / per_radius
    L = extent * a
    x = lattice([0.0, 0.0], [L, L], dx)
    if jitter:
        # a random offset of each particle (uniform, ±jitter·dx per axis) breaks the square
        # lattice's preferred 0°/45° directions, along which damage otherwise localises
        x = x + np.random.default_rng(seed + 7919).uniform(-jitter, jitter, x.shape) * dx
    r = np.hypot(x[:, 0], x[:, 1])
    charge = r < a
    if weibull_m is None:
        cls, factors = np.zeros(len(x), dtype=np.int64), np.ones(1)
    else:
        cls, factors = weibull_classes(len(x), weibull_m, classes, seed)
    nrock = factors.size
    mat = np.where(charge, nrock, cls)
    rho = np.where(charge, expl.density, rock.density)
    e = np.where(charge, expl.eos.E0 / expl.density, 0.0)
    st = make_state(x, dx, rho, mat=mat, e=e, nsv=NSV_RHT)
    st.t_light[:] = np.where(charge, r / expl.burn.D, 0.0)
    viscous_outer_edges(st, L, dx)
    el = rock_elastic_constants(rock)
    if elastic:
        mats = [
            elastic_material(el["E"], el["nu"], rock.density, f"{rock_name} (elastic)")
            for _ in factors
        ]
    else:
        mats = _rock_variants(rock, factors) if weibull_m is not None else [rock]
    mats.append(expl)
    # A probe is kept only if its peak has passed by t_read: the front reaches it at least
    # 2a/c_p before (the pulse rises over ≲ 2a/c_p, the burn time plus the wall's rise).
    probes = {
        float(q): ring_probes(st, q * a, dx, ~charge)
        for q in probe_radii
        if q * a < L - 2 * dx and q <= read_radius - 2.0
    }
    t_read = a / expl.burn.D + (read_radius - 1.0) * a / el["c_p"]
    meta = {
        "a": a,
        "dx": dx,
        "extent_m": L,
        "t_read": t_read,
        "t_end": end_factor * t_read,
        "D": expl.burn.D,
        "p_applied": applied_explosion_pressure(expl),
        "explosive": nrock,
        "rock": rock_name,
        "explosive_name": expl_name,
        "probes": probes,
        "weibull_m": weibull_m,
        "strength_factors": factors.tolist(),
        "seed": seed,
        **{k: v for k, v in el.items()},
    }
    cfg = SPHConfig(symmetry=[(0, 0.0), (1, 0.0)])
    return Case(st, mats, cfg, meta)


def applied_explosion_pressure(explosive) -> float:
    """Pressure of the JWL products at the constant-volume explosion state (V = 1, E = E0),
    p_s(1) on the isentrope through it (sph/borehole.py): the pressure the simulation
    actually puts in the hole, unlike the ideal ρ0D²/8 (the JWL sets do not reach their
    stated CJ point, docs/materials.md)."""
    eos_id, par = explosive.flatten()[:2]
    if eos_id != EOS_JWL:
        raise ValueError(f"{explosive.name}: a JWL explosive is needed")
    return float(isentrope_pressure(par, explosion_isentrope_C(par), 1.0))


def empirical_references(meta) -> dict:
    """The empirical references for a case: crushed radii (three estimates) and the
    attenuation-law exponents and wall pressure, each from the nominal borehole pressure
    P_b = ρ0D²/8 and from the pressure the simulation applies, the JWL explosion-state
    pressure p_e (Cui's coupled wall pressure scaled by p_e/P_b). Radii in units of a, as
    ``rc_<esen|kanchibotla|attenuation>_<nominal|applied>`` (analysis/crush.py)."""

    ex, rock = get_material(meta["explosive_name"]), get_material(meta["rock"])
    a, fc = meta["a"], rock.strength.fc
    pb = float(explosion_pressure(ex.density, ex.burn.D))
    pe = meta["p_applied"]
    pw = float(coupled_wall_pressure(ex.density, ex.burn.D, rock.density, meta["c_p"]))
    a_shock = float(attenuation_exponent(meta["nu"], "shock"))
    a_stress = float(attenuation_exponent(meta["nu"], "stress"))
    out = {"P_b": pb, "p_e": pe, "P_wall": pw, "alpha_shock": a_shock, "alpha_stress": a_stress}
    for tag, p, w in (("nominal", pb, pw), ("applied", pe, pw * pe / pb)):
        out[f"rc_esen_{tag}"] = crush.crushed_radius_esen(a, p, meta["E"], meta["nu"], fc) / a
        out[f"rc_kanchibotla_{tag}"] = float(crush.crushed_radius_kanchibotla(a, p, fc)) / a
        out[f"rc_attenuation_{tag}"] = crush.crushed_radius_attenuation(a, w, fc, a_shock) / a
    return out


def radial_stress_rows(x, S, p):
    """σ_rr = n·σ·n, n = x/|x|, σ = S − pI (tension positive; Voigt xx, yy, zz, xy)."""
    r = np.hypot(x[:, 0], x[:, 1])
    c, s = x[:, 0] / r, x[:, 1] / r
    return (S[:, 0] - p) * c * c + (S[:, 1] - p) * s * s + 2.0 * S[:, 3] * c * s


class ConfinedRun(NamedTuple):
    """What :func:`run_confined` returns: the solver at the end, the probe record times
    (T,) and σ_rr histories {r/a: (T, n_probe)}, the snapshots [(t, fields)], and the
    failure record (:func:`failure_record`, arrays in stable-id order)."""

    solver: object
    times: np.ndarray
    hist: dict
    snaps: list
    failure: dict


class FailureTracker:
    """Per particle (stable-id order): the damage-weighted mean pressure
    p̄_D = Σ p ΔD / Σ ΔD at which the damage accrued and the damage accrued at p < 0, so
    that an analysis can tell damage done under high confinement (crushing) from damage
    done near zero or negative pressure (tensile and low-pressure shear cracking) without
    touching the constitutive code. Call :meth:`update` after every step."""

    def __init__(self, n):
        self.d_prev = np.zeros(n)  # damage present at the start counts at the first update
        self.pd = np.zeros(n)
        self.dd = np.zeros(n)
        self.dd_t = np.zeros(n)

    def update(self, st):
        ids = st.id
        dD = np.maximum(st.damage - self.d_prev[ids], 0.0)
        self.pd[ids] += st.p * dD
        self.dd[ids] += dD
        self.dd_t[ids] += np.where(st.p < 0.0, dD, 0.0)
        self.d_prev[ids] = st.damage

    def record(self):
        with np.errstate(invalid="ignore", divide="ignore"):
            p_dam = np.where(self.dd > 0, self.pd / self.dd, np.nan)
        return {"p_damage": p_dam, "damage_tension": self.dd_t.copy()}


def run_confined(
    case: Case, t_end: float | None = None, record_every: int = 1, snapshots=()
) -> ConfinedRun:
    """Step the case to ``t_end`` (default meta["t_end"]), recording σ_rr of every probe
    particle (meta["probes"]: {key: stable ids}; any probe-ring case, also
    verification.pulse_cavity), at each time in ``snapshots`` (steps land on them) the solver
    fields, and at every step the :class:`FailureTracker` (its record goes into each
    snapshot's fields as "p_damage" and "damage_tension"). The steps are the run loop's
    (:func:`rockblast.run.step.march`): its dt control and its instability check after every
    step."""
    s = case.solver()
    t_end = case.meta["t_end"] if t_end is None else t_end
    probes = case.meta["probes"]
    times, hist, snaps = [], {q: [] for q in probes}, []
    inv = np.empty(s.state.n, dtype=np.int64)
    track = FailureTracker(s.state.n)

    def after_step(s, k):
        track.update(s.state)
        if k % record_every:
            return
        st = s.state
        inv[st.id] = np.arange(st.n)
        times.append(s.time)
        for q, ids in probes.items():
            rows = inv[ids]
            hist[q].append(radial_stress_rows(st.x[rows], st.S[rows], st.p[rows]))

    def at_stop(s, t):
        snaps.append((s.time, {**s.fields(), **track.record()}))

    march(s, t_end, after_step, snapshots, at_stop)
    return ConfinedRun(
        s, np.asarray(times), {q: np.asarray(v) for q, v in hist.items()}, snaps, track.record()
    )
