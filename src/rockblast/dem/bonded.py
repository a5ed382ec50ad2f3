"""Bonded-particle DEM (Potyondy & Cundall 2004, IJRMMS 41:1329–1364): discs with linear
contacts and parallel bonds, local damping, bond breakage (docs/dem.md, "Bonded
particles"; laws in rockblast.dem.bond, kernels in rockblast.dem.bond_kernels).

:class:`BondedDEMSystem` is a DEMSystem (the same System protocol and velocity-Verlet
step) whose force phase adds the bonds of a persistent list and local damping. Energy
books: those of DEMSystem plus the bonds' strain energy (``bond``) and the strain energy
the broken bonds held when they broke (``bond_break``); local damping's work is booked with
the dashpots (``damping``), as the leapfrog applies it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from rockblast.dem import bond, bond_kernels, bond_loop, kernels
from rockblast.dem.state import ContactParams
from rockblast.dem.system import DEMSystem
from rockblast.errors import InputError
from rockblast.materials.bonded import BondedParticleParams

_KIND_CODE = {"tension": bond.TENSION, "shear": bond.SHEAR}
_KIND_NAME = {v: k for k, v in _KIND_CODE.items()}
DT_SAFETY = 0.5  # ASSUMED: fraction of PFC's √(m/Σk) (docs/dem.md)


@dataclass(frozen=True)
class BondParams(BondedParticleParams):
    """A bonded rock as the DEM takes it: the material's micro-parameters (the library's
    unit, rockblast.materials.bonded.BondedParticleParams: its fields, units and checks,
    angles in degrees) plus the model's own numerics: the bond radius multiplier λ̄, the
    local damping α and the thickness t (m)."""

    radius_multiplier: float = 1.0
    local_damping: float = 0.7
    thickness: float = 1.0

    FIELDS = tuple(f.name for f in fields(BondedParticleParams))

    def __post_init__(self):
        super().__post_init__()
        for name in ("radius_multiplier", "thickness"):
            _check(name, getattr(self, name), lambda v: v > 0, "must be positive")
        _check("local_damping", self.local_damping, lambda v: 0 <= v < 1, "must be in [0, 1)")

    @classmethod
    def from_micro(cls, micro, **kw) -> BondParams:
        """From a BondedParticleParams (or anything with its fields)."""
        return cls(**{k: float(getattr(micro, k)) for k in cls.FIELDS}, **kw)

    def contact(self) -> ContactParams:
        """The linear contact: k_n = E* t, k_s = k_n/k* (bond.contact_stiffness), Coulomb
        friction μ, no dashpot (e = 1: the energy is taken by local damping)."""
        kn, ks = bond.contact_stiffness(
            self.effective_modulus, self.stiffness_ratio, self.thickness
        )
        return ContactParams(kn=kn, restitution=1.0, friction=self.friction, kt_ratio=ks / kn)


def _check(name, value, ok, why):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and ok(value)):
        raise InputError(name, value, why)


@dataclass
class Bonds:
    """The intact bonds: ``pair`` (n_b, 2) i < j, ``force`` (n_b, 3) = (F̄n, F̄s, M̄),
    ``geo`` (n_b, 5) = (k̄n, k̄s, A, I, R̄), ``strength`` (n_b, 3) = (σ̄c, c̄, tan φ̄)."""

    pair: np.ndarray
    force: np.ndarray
    geo: np.ndarray
    strength: np.ndarray

    @property
    def n(self) -> int:
        return int(self.pair.shape[0])

    def keep(self, mask) -> None:
        for k in ("pair", "force", "geo", "strength"):
            setattr(self, k, np.ascontiguousarray(getattr(self, k)[mask]))


def make_bonds(r, pair, params: BondParams) -> Bonds:
    """Unloaded bonds of ``params`` on the disc pairs ``pair`` (i < j)."""
    pair = np.ascontiguousarray(np.sort(np.asarray(pair, np.int64).reshape(-1, 2), axis=1))
    ra, rb = r[pair[:, 0]], r[pair[:, 1]]
    p = params
    rbar, area, inertia = bond.bond_geometry(ra, rb, p.radius_multiplier, p.thickness)
    kn, ks = bond.bond_stiffness(p.bond_modulus, ra, rb, p.bond_stiffness_ratio)
    geo = np.column_stack([kn, ks, area, inertia, rbar])
    tan_phi = math.tan(math.radians(p.friction_angle))
    strength = np.tile([p.tensile_strength, p.cohesion, tan_phi], (pair.shape[0], 1))
    return Bonds(pair, np.zeros((pair.shape[0], 3)), geo, strength)


def make_layered_bonds(r, pair, group, layers) -> Bonds:
    """Unloaded bonds on ``pair`` of a layered rock: a bond within one group gets its
    group's BondParams (``layers[g]``); a bond across two groups the weaker one's (the
    smaller bond modulus; ASSUMED: an interface no stronger nor stiffer than its weaker
    rock, for want of interface micro-parameters in cases.md §4)."""
    pair = np.ascontiguousarray(np.sort(np.asarray(pair, np.int64).reshape(-1, 2), axis=1))
    group = np.asarray(group, np.int64)
    gi, gj = group[pair[:, 0]], group[pair[:, 1]]
    modulus = np.array([p.bond_modulus for p in layers])
    owner = np.where(modulus[gi] <= modulus[gj], gi, gj)
    parts = [make_bonds(r, pair[owner == g], p) for g, p in enumerate(layers)]
    order = np.argsort(np.concatenate([np.flatnonzero(owner == g) for g in range(len(layers))]))
    cat = {k: np.concatenate([getattr(b, k) for b in parts])[order]
           for k in ("pair", "force", "geo", "strength")}  # fmt: skip
    return Bonds(**{k: np.ascontiguousarray(v) for k, v in cat.items()})


def bond_pairs(x, r, gap=1e-3) -> np.ndarray:
    """Pairs (i < j) of discs in contact or with a gap up to ``gap`` × the smaller radius:
    where P&C install bonds (their installation gap, ASSUMED 10⁻³ r here)."""
    n = len(r)
    grown = r * (1.0 + gap)
    keys = kernels.find_pairs(x, grown, np.ones(n, np.uint8), kernels.cell_size(grown))
    i, j = keys // n, keys % n
    d = np.hypot(*(x[i] - x[j]).T)
    ok = d - (r[i] + r[j]) <= gap * np.minimum(r[i], r[j])
    return np.column_stack([i[ok], j[ok]])


def check_packing(x, r, worst=0.5) -> None:
    """InputError ``discs`` for a degenerate packing: non-finite centres, or two discs
    overlapping by more than ``worst`` × the smaller radius (coincident centres included):
    released, such an overlap is a spring loaded far past any rock's strength."""
    x = np.asarray(x, float)
    if not np.all(np.isfinite(x)):
        raise InputError("discs", "non-finite centre", "every disc centre must be finite")
    n = len(r)
    if n < 2:
        return
    keys = kernels.find_pairs(x, r, np.ones(n, np.uint8), kernels.cell_size(r))
    i, j = keys // n, keys % n
    over = (r[i] + r[j] - np.hypot(*(x[i] - x[j]).T)) / np.minimum(r[i], r[j])
    if over.size and over.max() > worst:
        k = int(np.argmax(over))
        why = f"discs {i[k]} and {j[k]} overlap by {over[k]:.2f} of the smaller radius"
        raise InputError("discs", f"overlap {over[k]:.3g}", f"{why} (at most {worst})")


class BondedDEMSystem(DEMSystem):
    """Discs ``state`` with the contacts and local damping of ``params`` (a BondParams)
    and ``bonds`` (a Bonds; default: bonds on every pair :func:`bond_pairs` finds);
    ``undamped`` masks discs exempt from local damping; ``check``: refuse a degenerate
    packing (:func:`check_packing`; off while a packing is being made); ``layers`` the
    BondParams of each contact group of a layered rock (``state.group`` indexes it; default
    ``[params]``): their contacts go to the kernels' table (rockblast.dem.state.pair_table),
    the bonds carry their own stiffness and strength (:func:`make_layered_bonds`); local
    damping is ``params``'s for all."""

    # no dashpots: the contacts' tangential springs take the drift velocity v½, the step's
    # real displacement (with vⁿ⁺¹ predicted, a sticking spring loses energy every step)
    predict_velocity = False

    def __init__(
        self, state, params: BondParams, bonds=None, walls=None, undamped=None, check=True,
        layers=None, **kw,
    ):  # fmt: skip
        if check:
            check_packing(state.x, state.r)
        self.bond_params = params
        self.layers = [params] if layers is None else list(layers)
        # discs exempt from local damping (driven platens, whose reaction is measured)
        self.damped = np.ones(state.n, bool) if undamped is None else ~np.asarray(undamped, bool)
        if bonds is None:
            pairs = bond_pairs(state.x, state.r)
            bonds = (
                make_bonds(state.r, pairs, params)
                if layers is None
                else make_layered_bonds(state.r, pairs, state.group, self.layers)
            )
        self.bonds = bonds
        self.alpha_local = float(params.local_damping)
        self.bond_stored = 0.0
        self.released = 0.0
        self.breaks = {k: [] for k in ("i", "j", "time", "kind", "fn", "fs", "mb")}
        self._springs = None
        groups = None if layers is None else [p.contact() for p in self.layers]
        first = params.contact() if groups is None else groups[0]
        super().__init__(state, first, walls, groups=groups, **kw)

    def stable_dt(self) -> float:
        """PFC's rule dt = min(√(m/k_tran), √(I/k_rot)) × DT_SAFETY (Itasca, PFC 5.0
        documentation, 'Timestep determination'): k_tran the sum over a disc's bonds of
        k̄nA + k̄sA plus, for the contacts that may form, max(bonds, 4) × (k_n + k_s);
        k_rot the bonds' k̄nI + (k̄sA + k_s)a² (a = r). With loads (a blast model, stepped
        one by one) it is kept until a bond breaks (a broken bond only lengthens it: the
        kept step stays stable)."""
        if not self.loads:
            return self._stable_dt()
        key = (self.bonds.n, self.state.n)
        if getattr(self, "_dt_key", None) == key:
            return self._dt_kept
        self._dt_key, self._dt_kept = key, self._stable_dt()
        return self._dt_kept

    def _stable_dt(self) -> float:
        s, b = self.state, self.bonds
        row = self._par[s.group]  # (n, G, 7): each disc's contacts with every group
        kn, kt = row[:, :, 0].max(axis=1), row[:, :, 1].max(axis=1)
        kc = kn + kt
        cnt = np.zeros(s.n)
        ktr = np.zeros(s.n)
        krot = np.zeros(s.n)
        g = b.geo
        for side in (0, 1):
            ii = b.pair[:, side]
            np.add.at(cnt, ii, 1.0)
            np.add.at(ktr, ii, (g[:, 0] + g[:, 1]) * g[:, 2])
            np.add.at(krot, ii, g[:, 0] * g[:, 3] + (g[:, 1] * g[:, 2] + kt[ii]) * s.r[ii] ** 2)
        ktr += np.maximum(cnt, 4.0) * kc
        krot += 4.0 * kt * s.r**2
        free = ~s.fixed
        if not free.any():
            return np.inf
        t_tr = np.sqrt(s.mass[free] / ktr[free]).min()
        t_rot = np.sqrt(s.inertia[free] / krot[free]).min()
        return DT_SAFETY * float(min(t_tr, t_rot))

    def kick_drift(self, dt: float) -> None:
        self._springs = (self.pairs, self.pair_xi, self.wall_keys, self.wall_xi)
        super().kick_drift(dt)

    def _opened(self) -> float:
        """Tangential spring energy ½k_t ξ² of the contacts that opened this step: the
        contact law drops their history, so it is booked with the friction (ASSUMED: a
        spring of at most (μ f_n)²/2k_t, f_n → 0 as the contact opens; docs/dem.md)."""
        keys, xi, wkeys, wxi = self._springs
        par, g, nw = self._par, self.state.group, self.walls.n
        out = bond_loop.opened_energy(keys, xi, self.pairs, par, g, self.state.n, False)
        return out + bond_loop.opened_energy(wkeys, wxi, self.wall_keys, par, g, max(nw, 1), True)

    def _more_forces(self, dt, f, tq, fd, td, v, w) -> None:
        s, b = self.state, self.bonds
        if self._springs is not None:
            self.dissipated[1] += self._opened()
        en = np.zeros(2)
        if b.n:
            status = bond_kernels.bond_forces(
                s.x, s.v, s.w, s.r, b.pair, b.force, b.geo, b.strength, dt, f, tq, en
            )
            broken = status != bond.INTACT
            if broken.any():
                self._record(broken, status, self.time + self._dt)
        self.bond_stored = float(en[0])
        self.released += float(en[1])
        if self.alpha_local > 0:
            rot = self._inv_i > 0
            bond_kernels.local_damping_forces(
                f,
                tq,
                v,
                w,
                s.mass,
                self._moving & self.damped,
                rot,
                self.gravity,
                self.alpha_local,
                fd,
                td,
            )

    def _record(self, broken, status, t_break) -> None:
        b, rec = self.bonds, self.breaks
        for c in np.flatnonzero(broken):
            for k, val in zip(("i", "j"), b.pair[c], strict=True):
                rec[k].append(int(val))
            rec["time"].append(t_break)
            rec["kind"].append("tension" if status[c] == bond.TENSION else "shear")
            for k, val in zip(("fn", "fs", "mb"), b.force[c], strict=True):
                rec[k].append(float(val))
        b.keep(~broken)

    def advance(self, nsteps: int, dt: float) -> None:
        """``nsteps`` steps in compiled calls (rockblast.dem.bond_loop; the same as
        ``step``), one more call after each step in which bonds broke; with loads, step
        by step."""
        if self.loads:
            return self._step_loop(nsteps, dt)
        s, w, b = self.state, self.walls, self.bonds
        en = np.array([*self.dissipated, self.stored, self.bond_stored, self.released])
        walls = (w.a, w.b, w.corner, w.before, w.after)
        st = (s.x, s.v, s.w, s.theta, self.acc, self.alpha, self.fd, self.td)
        left = int(nsteps)
        while left > 0:
            hist = (self.pairs, self.pair_xi, self.pair_mk)
            hist += (self.wall_keys, self.wall_xi, self.wall_mk)
            self.time, hist, done, status = bond_loop.advance_bonded(
                left, float(dt), self.time, st, self._inv_m, self._inv_i, s.mass, s.t_start,
                s.fixed, s.r, s.drag * s.mass, self._cell, self.gravity, self._par, s.group, walls,
                hist, (b.pair, b.force, b.geo, b.strength), self.alpha_local, self.damped, en,
            )  # fmt: skip
            self.pairs, self.pair_xi, self.pair_mk = hist[:3]
            self.wall_keys, self.wall_xi, self.wall_mk = hist[3:]
            left -= done
            self.step_count += done
            broken = status != bond.INTACT
            if broken.any():
                self._record(broken, status, self.time)
        self.dissipated[:] = en[:2]
        self.stored, self.bond_stored, self.released = (float(e) for e in en[2:])
        self._dt = float(dt)
        self._springs = None
        self._flags(self.time)

    def energies(self) -> dict[str, float]:
        out = super().energies()
        out.pop("total")
        out["bond"] = self.bond_stored
        out["bond_break"] = self.released
        out["total"] = sum(out.values())
        return out

    _BOND = ("pair", "force", "geo", "strength")

    def get_state(self) -> dict:
        out = super().get_state()
        out.update({f"bond_{k}": getattr(self.bonds, k).copy() for k in self._BOND})
        out.update(bond_stored=self.bond_stored, released=self.released)
        # the breaks as arrays (the kind as its code, bond.TENSION or bond.SHEAR), and the
        # bonds and breaks named as of varying length (run/checkpoint.py)
        br = self.breaks
        out["breaks"] = {
            "i": np.array(br["i"], np.int64),
            "j": np.array(br["j"], np.int64),
            "kind": np.array([_KIND_CODE[k] for k in br["kind"]], np.int64),
            **{k: np.array(br[k], float) for k in ("time", "fn", "fs", "mb")},
            "variable_length": np.array(list(self.breaks), dtype=str),
        }
        bonds = [f"bond_{k}" for k in self._BOND]
        out["variable_length"] = np.concatenate([out["variable_length"], np.array(bonds)])
        return out

    def set_state(self, state: dict) -> None:
        super().set_state(state)
        for k in self._BOND:
            setattr(self.bonds, k, np.array(state[f"bond_{k}"]))
        self.bond_stored, self.released = float(state["bond_stored"]), float(state["released"])
        br = state["breaks"]
        self.breaks = {k: np.asarray(br[k]).tolist() for k in ("i", "j", "time", "fn", "fs", "mb")}
        self.breaks["kind"] = [
            k if isinstance(k, str) else _KIND_NAME[int(k)] for k in np.asarray(br["kind"]).tolist()
        ]
