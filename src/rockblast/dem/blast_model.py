"""A blast model of bonded-particle rock after Cui, Liu, Xie & Qian (2023), Front. Earth
Sci. 10:1036339 (PFC2D; docs/dem.md, "Blast loading"): a bonded rectangle with one or
more holes, the in-situ stress installed by servo walls around the empty holes, the walls
then replaced by their reaction forces and viscous boundaries on the outer discs, the
holes loaded by particle expansion (or boundary pressure) with their delays, and
measuring circles recording the average stress.

Steps of :func:`build`:

1. pack the rectangle (rockblast.dem.specimen.pack, P&C's genesis) and bond it;
2. take the discs inside each hole out (rockblast.dem.expansion.carve: the blast
   particles of an expansion hole);
3. servo walls (rockblast.dem.servo) bring the block to the in-situ stress with local
   damping, the holes empty (Kirsch's field forms around them);
4. the walls' forces on the discs become constant forces
   (rockblast.dem.viscous.ConstantForces) and the outer discs get Lysmer dashpots with
   c_p, c_s of the assembly's macroscopic E, ν (rockblast.dem.viscous.wave_speeds, plane
   medium) and its bulk density Σm/(W H);
5. local damping is set to ``blast_damping`` (ASSUMED 0: the waves are not damped, the
   dashpots take them at the boundary) and the hole loads are added.

Layers (``layers``, a list of :class:`Layer`: horizontal bands of rock, each with its own
micro-parameters, density and macroscopic E, ν): the block is packed once (with ``params``,
ASSUMED: one packing for all, as a PFC specimen is generated once and then given its
groups' properties), each disc takes the layer its centre lies in (its contact group,
rockblast.dem.state.pair_table: a soft–hard contact is the two discs' springs in series),
its layer's density, and the bonds their layer's parameters (across the interface the
weaker layer's: rockblast.dem.bonded.make_layered_bonds); the dashpots of each layer's
outer discs take its layer's ρ, c_p, c_s.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from rockblast.dem.bonded import BondedDEMSystem, BondParams, Bonds, make_layered_bonds
from rockblast.dem.expansion import HoleExpansion, HolePressure, carve
from rockblast.dem.measure import average_stresses, radial_hoop
from rockblast.dem.servo import ServoBox, settle
from rockblast.dem.specimen import pack
from rockblast.dem.state import discs
from rockblast.dem.viscous import ConstantForces, ViscousBoundary, outer_discs, wave_speeds
from rockblast.errors import InputError


@dataclass(frozen=True)
class Hole:
    """A blast hole: ``center`` (m), ``radius`` a (m), ``history`` P(t) (Pa), ``delay``
    (s), ``method`` "expansion" (matched particle expansion) or "pressure" (boundary
    discs)."""

    center: tuple[float, float]
    radius: float
    history: Callable[[float], float]
    delay: float = 0.0
    method: str = "expansion"

    def __post_init__(self):
        if self.method not in ("expansion", "pressure"):
            raise InputError("method", self.method, 'must be "expansion" or "pressure"')


@dataclass(frozen=True)
class Layer:
    """A horizontal band ``bottom`` ≤ y < ``top`` (m) of rock with micro-parameters
    ``params`` (BondParams), disc ``density`` (kg/m³) and the macroscopic ``modulus``,
    ``poisson`` of its assembly (for its dashpots)."""

    bottom: float
    top: float
    params: BondParams
    density: float
    modulus: float
    poisson: float

    def __post_init__(self):
        if not (math.isfinite(self.bottom) and math.isfinite(self.top) and self.top > self.bottom):
            raise InputError("layers", (self.bottom, self.top), "a layer needs top > bottom")
        for name in ("density", "modulus"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise InputError(name, v, "must be positive")
        if not (0.0 <= self.poisson < 0.5):
            raise InputError("poisson", self.poisson, "must be in [0, 0.5)")


def layer_of(y, layers) -> np.ndarray:
    """The index of the layer holding each height ``y`` (a point above the top layer
    belongs to it, below the bottom one to that; the layers must tile without gaps)."""
    y = np.asarray(y, float)
    bottoms = np.array([lay.bottom for lay in layers])
    order = np.argsort(bottoms)
    k = np.clip(np.searchsorted(bottoms[order], y, side="right") - 1, 0, len(layers) - 1)
    return order[k].astype(np.int64)


@dataclass
class BlastModel:
    """The built model: ``system`` (a BondedDEMSystem carrying the loads), the hole loads
    ``holes``, the ``boundary`` loads (constant forces, dashpots), the wave speeds
    ``cp``, ``cs``, the bulk ``density``, the servo's last wall stresses ``in_situ`` (Pa)
    and the steps it took."""

    system: BondedDEMSystem
    holes: list
    boundary: list
    cp: float
    cs: float
    density: float
    in_situ: np.ndarray
    servo_steps: int
    width: float
    height: float
    layers: tuple = ()

    def record(self, duration, points, radius, center=None, every=5) -> dict:
        """Run for ``duration`` (s), every ``every`` steps the average stress in circles
        of ``radius`` at ``points`` (k, 2): returns t (m,), sigma (m, k, 2, 2) and the
        radial and hoop stresses about ``center`` (default the first hole's), compression
        positive, and the same at the start (``sigma_r0``, ``sigma_t0``)."""
        pts = np.asarray(points, float).reshape(-1, 2)
        c = np.asarray(self.holes[0].center if center is None else center, float)
        thick = self.system.bond_params.thickness

        def sample():
            sig = average_stresses(self.system, pts, radius, thick)
            rh = np.array([radial_hoop(s, c, p) for s, p in zip(sig, pts, strict=True)])
            return sig, rh

        s0, rh0 = sample()
        dt = self.system.stable_dt()
        t, sig, rh = [], [], []
        end = self.system.time + duration
        while self.system.time < end:
            self.system.advance(every, dt)
            s, r = sample()
            t.append(self.system.time)
            sig.append(s)
            rh.append(r)
        rh = np.array(rh)
        return {
            "t": np.array(t), "sigma": np.array(sig), "sigma_r": rh[..., 0], "sigma_t": rh[..., 1],
            "sigma0": s0, "sigma_r0": rh0[:, 0], "sigma_t0": rh0[:, 1],
        }  # fmt: skip


def _copy(b: Bonds) -> Bonds:
    return Bonds(b.pair.copy(), b.force.copy(), b.geo.copy(), b.strength.copy())


def build(width, height, params: BondParams, density, r_min, r_max, holes, modulus, poisson,
          in_situ=5e6, porosity=0.16, seed=0, sigma0=1e6, blast_damping=0.0, xi=1.0, eta=1.0,
          specimen=None, layers=None) -> BlastModel:  # fmt: skip
    """The model of the module docstring. ``params`` the rock's micro-parameters (with
    the packing's local damping for the servo stage), ``density`` the discs' solid
    density, ``holes`` a list of :class:`Hole`, ``modulus`` and ``poisson`` the assembly's
    macroscopic E, ν (a uniaxial test, rockblast.dem.material_test) for the dashpots,
    ``in_situ`` the isotropic stress (Pa; a pair for σ_h, σ_v); ``specimen`` an already
    packed one (rockblast.dem.specimen.Specimen of the same box) to reuse; ``layers`` a
    list of :class:`Layer` (module docstring; ``density``, ``modulus``, ``poisson`` are
    then the layers', ``params`` packs the block and sets the servo stage's damping)."""
    if not holes:
        raise InputError("holes", holes, "a blast model needs at least one hole")
    for h in holes:
        cx, cy = h.center
        if not (h.radius < cx < width - h.radius and h.radius < cy < height - h.radius):
            raise InputError("holes", h.center, "a hole must lie inside the block")
    sp = specimen or pack(width, height, r_min, r_max, porosity, density, params, seed=seed,
                          sigma0=sigma0)  # fmt: skip
    state, bonds = sp.state, _copy(sp.bonds)
    layers = list(layers or [])
    lp = [lay.params for lay in layers] or None
    if layers:
        group = layer_of(state.x[:, 1], layers)
        dens = np.array([lay.density for lay in layers])[group]
        state = discs(state.x, state.r, dens, group=group)
        bonds = make_layered_bonds(state.r, bonds.pair, group, lp)
    bulk = float(np.sum(state.mass)) / (width * height)
    blast = []
    for h in holes:
        state, bonds, bx, br = carve(state, bonds, h.center, h.radius)
        blast.append((bx, br))
    st = discs(state.x.copy(), state.r, state.mass / (math.pi * state.r**2), group=state.group)
    thick = params.thickness
    kn = max(p.contact().kn for p in (lp or [params]))
    servo = ServoBox((0.0, width, 0.0, height), in_situ, kn, thickness=thick)
    system = BondedDEMSystem(st, params, bonds=bonds, gravity=(0.0, 0.0), loads=[servo],
                             layers=lp)  # fmt: skip
    steps = settle(system, servo)
    idx, force = servo.reaction(st.x, st.r, kn=system.disc_kn())
    oi, on, ol = outer_discs(st.x, st.r)
    boundary = [ConstantForces(idx, force)]
    if not layers:
        cp, cs = wave_speeds(modulus, poisson, bulk)
        boundary.append(
            ViscousBoundary(oi, on, bulk, cp, cs, length=ol, thickness=thick, xi=xi, eta=eta)
        )
    else:
        cp, cs, bulk = np.zeros(len(layers)), np.zeros(len(layers)), np.zeros(len(layers))
        for g, lay in enumerate(layers):
            own = st.group == g
            area = width * (min(lay.top, height) - max(lay.bottom, 0.0))
            bulk[g] = float(np.sum(st.mass[own])) / area
            cp[g], cs[g] = wave_speeds(lay.modulus, lay.poisson, bulk[g])
            k = own[oi]
            if k.any():
                boundary.append(ViscousBoundary(oi[k], on[k], bulk[g], cp[g], cs[g], length=ol[k],
                                                thickness=thick, xi=xi, eta=eta))  # fmt: skip
    loads = []
    for h, (bx, br) in zip(holes, blast, strict=True):
        if h.method == "expansion":
            loads.append(HoleExpansion(h.center, h.radius, h.history, bx, br, h.delay, thick))
        else:
            loads.append(HolePressure(h.center, h.radius, h.history, h.delay, thick))
    blast_params = replace(params, local_damping=blast_damping)
    final = BondedDEMSystem(st, blast_params, bonds=system.bonds, gravity=(0.0, 0.0),
                            loads=boundary + loads, layers=lp)  # fmt: skip
    return BlastModel(final, loads, boundary, cp, cs, bulk, servo.sigma.copy(), steps,
                      width, height, tuple(layers))  # fmt: skip


def attenuation(pressure, r, a, poisson, zone="wave"):
    """Peak radial stress σ_r = P (r/a)^−α and hoop stress σ_θ = −λ σ_r of a blast hole
    of radius a: α = 2 + λ in the shock zone, 2 − λ in the stress-wave zone, λ = μd/(1 −
    μd), μd = 0.8 ν the dynamic Poisson ratio (Cui et al. 2023 after the blasting
    literature). Returns (σ_r, σ_θ, α)."""
    mu_d = 0.8 * poisson
    lam = mu_d / (1.0 - mu_d)
    alpha = 2.0 + lam if zone == "shock" else 2.0 - lam
    sr = pressure * (np.asarray(r, float) / a) ** (-alpha)
    return sr, -lam * sr, alpha


def kirsch(s0, a, r, theta=0.0, k=1.0):
    """Kirsch's stresses around an empty hole of radius a in a plate under σ_v = s0,
    σ_h = k s0 (compression positive; θ from the horizontal): returns (σ_r, σ_θ).
    Kirsch (1898), Z. VDI 42:797–807; any rock-mechanics text (Jaeger, Cook & Zimmerman
    2007, §8.4)."""
    q = (np.asarray(a, float) / np.asarray(r, float)) ** 2
    mean, dev = 0.5 * (1.0 + k) * s0, 0.5 * (k - 1.0) * s0
    c2 = np.cos(2.0 * np.asarray(theta, float))
    sr = mean * (1.0 - q) + dev * (1.0 - 4.0 * q + 3.0 * q * q) * c2
    st = mean * (1.0 + q) - dev * (1.0 + 3.0 * q * q) * c2
    return sr, st


__all__ = ["BlastModel", "Hole", "Layer", "layer_of", "attenuation", "build", "kirsch"]
