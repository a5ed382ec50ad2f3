"""The SPH solver: state + material table + configuration, driven by the run loop.

Implements :class:`rockblast.run.protocol.Solver`. A step is the sequence of named passes
kick_drift → (neighbour rebuild if the skin is used up) → kinematics → constitutive →
stress_forces (+ body force, viscous boundary) → kick; see update.py (the leapfrog) and
interactions.py (the equations).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numba
import numpy as np

from rockblast.errors import InstabilityError
from rockblast.materials.table import ALPHA, BETA, MaterialTable
from rockblast.sph import axisymmetric, interactions, kernels, neighbours, update
from rockblast.sph.boundaries import Ground, apply_ground, viscous_forces
from rockblast.sph.state import FIELDS, GHOST, RATES, SCRATCH, VISCOUS, ParticleState

_REASONS = {1: "non-finite value (NaN/Inf)", 2: "non-positive density", 3: "runaway velocity"}


@dataclass
class SPHConfig:
    """Numerical options (SI). ``skin`` is a fraction of the largest support radius 2h;
    ``symmetry`` a list of (axis, coordinate) planes (at most one per axis).
    ``axisymmetric``: 2D in (r, z) = (x, y), r ≥ 0, masses per radian, the axis a
    symmetry plane (0, 0.0) (rockblast.sph.axisymmetric)."""

    kernel: str = "cubic"
    cfl: float = 0.3
    acc_factor: float = 0.25
    artificial_stress: bool = True
    as_n: int = 4
    xsph_eps: float = 0.0
    skin: float = 0.1
    gravity: tuple = ()
    symmetry: list = field(default_factory=list)
    ground: Ground | None = None
    v_max: float = 1.0e5
    threads: int | None = None
    h_range: tuple = (0.5, 4.0)  # adaptive h stays within these multiples of h0
    one_sided_ratio: float = 10.0  # density ratio above which interfaces are one-sided
    axisymmetric: bool = False


class SPHSolver:
    """``SPHSolver(state, materials, config)``: materials is a :class:`MaterialTable` or a
    list of Material / SolverMaterial objects, indexed by ``state.mat``."""

    def __init__(
        self, state: ParticleState, materials, config: SPHConfig | None = None, time: float = 0.0
    ):
        self.name = "sph"  # the system's name in a Simulation (checkpoint key)
        self.state = state
        self.table = materials if isinstance(materials, MaterialTable) else MaterialTable(materials)
        self.config = config or SPHConfig()
        self.time = float(time)
        self.step_count = 0
        self.rebuilds = 0
        # External loads (e.g. sph.borehole.BoreholeLoad): objects with
        # apply(state, time, acc), called after the stress forces at the force time.
        self.loads: list = []
        self._t_forces = self.time
        cfg = self.config
        if cfg.threads:
            numba.set_num_threads(int(cfg.threads))
        if state.nsv < self.table.nsv:
            raise ValueError(f"state has nsv={state.nsv}, the materials need {self.table.nsv}")
        if state.n and int(state.mat.max()) >= self.table.nmat:
            raise ValueError("a particle refers to a material id beyond the table")
        d = state.dim
        self._axi = axisymmetric.check(cfg, state) if cfg.axisymmetric else None
        unset = state.dx0 <= 0.0
        area = state.mass / state.rho / (state.x[:, 0] if cfg.axisymmetric else 1.0)
        state.dx0[unset] = area[unset] ** (1.0 / d)
        state.h0[state.h0 <= 0.0] = state.h[state.h0 <= 0.0]
        self._dimtag = np.zeros((1,) * d)
        self._kid = kernels.KERNEL_IDS[cfg.kernel]
        self._sigma = kernels.sigma(self._kid, d)
        self._av = np.ascontiguousarray(self.table.props[:, [ALPHA, BETA]])
        ratio = float(np.median(state.h / state.dx0)) if state.n else 1.3
        wq = kernels.shape_numpy(self._kid, d, 1.0 / ratio)[0]
        self._as_winv = 1.0 / float(wq) if wq > 0 else 0.0
        self._sym_on, self._sym_c = symmetry_arrays(cfg.symmetry, state)
        self._sym_sgn = mirror_signs()
        self._g = np.zeros(d)
        if len(cfg.gravity):
            self._g[:] = cfg.gravity
        self._dt_cache = None
        self._rebuild()
        self._eos()
        self._initial_rates()

    # ------------------------------------------------------------------ passes
    def _eos(self):
        s, t = self.state, self.table
        update.eos_pass(
            self.time,
            s.rho,
            s.e,
            s.S,
            s.p,
            s.c,
            s.mat,
            s.damage,
            s.burn,
            s.t_light,
            s.dx0,
            t.eos_id,
            t.eos_par,
            t.props,
            self.config.artificial_stress,
            s.sig,
            s.rstress,
            s.mass,
            s.vol,
        )

    def _skin(self, h=None) -> float:
        h = self.state.h if h is None else h
        return self.config.skin * kernels.SUPPORT * float(h.max())

    def _rebuild(self, positions=None):
        """Sort particles by cell and build the lists from ``positions`` (default: x).

        set_state passes the checkpointed build positions, for which the stored order is
        already sorted, so the lists come out exactly as in the uninterrupted run."""
        s = self.state
        if s.n == 0:
            self._offsets = np.zeros(1, dtype=np.int64)
            self._idx = np.zeros(0, dtype=np.int32)
            self._x_build, self._h_build = s.x.copy(), s.h.copy()
            self._skin_build = 0.0
            return
        xb = s.x if positions is None else positions
        hb = s.h if positions is None else self._h_build
        skin = self._skin(hb)
        cutoff = kernels.SUPPORT * float(hb.max()) + skin
        origin, size, ncell = neighbours.grid_for(xb, cutoff)
        cells = neighbours.cell_index(xb, origin, size, ncell)
        order, start = neighbours.counting_sort(cells, int(np.prod(ncell)))
        if positions is None:
            self._permute(order)
            self._x_build = s.x.copy()
            self._h_build = s.h.copy()
        elif not np.array_equal(order, np.arange(s.n)):
            raise ValueError("checkpoint order does not match its build positions")
        self._offsets, self._idx = neighbours.build_lists(
            self._x_build,
            self._h_build,
            skin,
            origin,
            size,
            ncell,
            start,
            self._sym_on,
            self._sym_c,
        )
        ghost = (s.flags & GHOST) != 0
        if ghost.any():
            self._offsets, self._idx = neighbours.drop_ghost_pairs(self._offsets, self._idx, ghost)
        self._skin_build = skin
        self.rebuilds += 1

    def _permute(self, order):
        s = self.state
        for name in list(FIELDS) + list(RATES) + list(SCRATCH):
            arr = getattr(s, name)
            arr[...] = np.take(arr, order, axis=0)

    def _kinematics(self, hd: float):
        s, cfg = self.state, self.config
        # axisymmetric: the in-plane sums take the planar density ρr and the areas V/r
        # (rockblast.sph.axisymmetric); the hoop rate is added after
        rho, vol = (s.rho, s.vol) if self._axi is None else self._axi.planar(s)
        interactions.kinematics(
            self._dimtag,
            hd,
            s.x,
            s.v,
            s.acc,
            s.mass,
            rho,
            vol,
            s.c,
            s.h,
            s.mat,
            self._offsets,
            self._idx,
            self._sym_c,
            self._kid,
            self._sigma,
            self._av,
            cfg.xsph_eps,
            cfg.one_sided_ratio,
            s.strain_rate,
            s.spin,
            s.acc_av,
            s.de_av,
            s.xsph,
            s.vpred,
        )
        if self._axi is not None:
            self._axi.hoop_rate(s, hd, self._lists())

    def _forces(self):
        s, cfg = self.state, self.config
        rho, vol, sig, rstress = s.rho, s.vol, s.sig, s.rstress
        if self._axi is not None:  # the flux r·σ on the planar density (sph.axisymmetric)
            rho, vol = self._axi.planar(s)
            sig, rstress = self._axi.fluxes(s, cfg.artificial_stress)
        interactions.stress_forces(
            self._dimtag,
            s.x,
            s.vpred,
            vol,
            rho,
            s.h,
            s.mat,
            sig,
            rstress,
            s.acc_av,
            self._offsets,
            self._idx,
            self._sym_c,
            self._sym_sgn,
            self._kid,
            self._sigma,
            cfg.artificial_stress,
            cfg.as_n,
            self._as_winv,
            cfg.one_sided_ratio,
            s.acc,
            s.de_as,
            self._axi is not None,
        )
        if self._axi is not None:
            self._axi.hoop_forces(s, self._lists())
        if self._g.any():
            s.acc += self._g
        if np.any(s.flags & VISCOUS):
            # axisymmetric: barea is the in-plane length, the ring's area r·barea per
            # radian goes with the per-radian mass (rockblast.sph.axisymmetric)
            barea = s.barea if self._axi is None else self._axi.ring_area(s)
            viscous_forces(
                s.v,
                s.rho,
                s.c,
                s.mass,
                s.mat,
                s.damage,
                s.flags,
                s.bnormal,
                barea,
                self.table.props,
                s.acc,
            )
        for load in self.loads:
            load.apply(s, self._t_forces, s.acc)

    def _lists(self):
        """The neighbour lists and kernel, for passes outside interactions.py."""
        return self._offsets, self._idx, self._sym_c, self._kid, self._sigma

    def _initial_rates(self):
        """Accelerations at the initial state, so that the first half-kick has them."""
        self._kinematics(0.0)
        self._t_forces = self.time
        self._forces()

    def _maybe_rebuild(self):
        dmax, hmax = neighbours.max_drift(self.state.x, self._x_build, self.state.h, self._h_build)
        if 2.0 * dmax + 2.0 * max(hmax, 0.0) > self._skin_build:
            self._rebuild()

    # ------------------------------------------------------------------ protocol
    def stable_dt(self) -> float:
        if self._dt_cache is None:
            s, cfg = self.state, self.config
            self._dt_cache = float(
                update.stable_dt(
                    s.x,
                    s.v,
                    s.acc,
                    s.rho,
                    s.c,
                    s.h,
                    s.mat,
                    s.damage,
                    s.flags,
                    self.table.props,
                    cfg.cfl,
                    cfg.acc_factor,
                )
            )
        return self._dt_cache

    def step(self, dt: float) -> None:
        """One leapfrog step of this system alone (the phases of simulation/system.py)."""
        t_new = self.time + dt
        self.kick_drift(dt)
        self.update(dt, t_new)
        self.forces(t_new)
        self.kick(dt)

    # The four phases of a step, so that a Simulation can interleave couplings (a ghost
    # layer set from an FEM far field) between them; ``step`` runs them in order.
    def kick_drift(self, dt: float) -> None:
        """v½ = v + ½dt a, x ← x + dt v½ (ground contact on the positions)."""
        s, cfg = self.state, self.config
        update.kick_drift(self._dimtag, dt, s.x, s.v, s.acc, s.xsph, s.flags)
        if cfg.ground is not None:
            apply_ground(s, cfg.ground, positions=True)

    def update(self, dt: float, t_new: float) -> None:
        """Neighbour lists if the skin is used up, kinematics at the mid-step geometry and
        the constitutive update to the end of the step."""
        s, cfg, t = self.state, self.config, self.table
        self._maybe_rebuild()
        self._kinematics(0.5 * dt)
        update.constitutive(
            self._dimtag,
            dt,
            t_new,
            s.rho,
            s.e,
            s.S,
            s.p,
            s.c,
            s.strain_rate,
            s.spin,
            s.de_av,
            s.de_as,
            s.mat,
            s.damage,
            s.eps_p,
            s.sv,
            s.w_plastic,
            s.burn,
            s.t_light,
            s.dx0,
            t.eos_id,
            t.eos_par,
            t.strength_id,
            t.strength_par,
            t.failure_id,
            t.failure_par,
            t.props,
            cfg.artificial_stress,
            s.sig,
            s.rstress,
            s.h,
            s.h0,
            s.mass,
            cfg.h_range[0],
            cfg.h_range[1],
            s.vol,
        )
        if self._axi is not None:  # h from the area in the plane, not the ring volume
            self._axi.adaptive_h(s, t.props, cfg.h_range[0], cfg.h_range[1])
        self._maybe_rebuild()

    def forces(self, t_new: float) -> None:
        """Accelerations from the end-of-step stress (+ gravity, dashpots, loads)."""
        self._t_forces = t_new
        self._forces()

    def kick(self, dt: float) -> None:
        """v = v½ + ½dt a (ground contact on the velocities); time advances by dt."""
        s, cfg = self.state, self.config
        update.kick(self._dimtag, dt, s.v, s.acc, s.flags)
        if cfg.ground is not None:
            apply_ground(s, cfg.ground, positions=False)
        self.time = self.time + dt
        self.step_count += 1
        self._dt_cache = None

    def check(self) -> None:
        s = self.state
        code = update.bad_particles(s.x, s.v, s.rho, s.e, s.p, s.S, self.config.v_max)
        bad = np.nonzero(code)[0]
        if bad.size:
            reason = "; ".join(sorted({_REASONS[int(c)] for c in code[bad]}))
            raise InstabilityError(
                self.time,
                self.step_count,
                s.id[bad].tolist(),
                [self.table.names[m] for m in s.mat[bad]],
                reason,
            )

    def _by_id(self) -> np.ndarray:
        return np.argsort(self.state.id, kind="stable")

    def fields(self) -> dict[str, np.ndarray]:
        """Per-particle output fields in stable-id order (see run.protocol)."""
        s = self.state
        o = self._by_id()
        stress = s.S[o].copy()
        stress[:, :3] -= s.p[o, None]
        return {
            "x": s.x[o],
            "v": s.v[o],
            "rho": s.rho[o],
            "p": s.p[o],
            "stress": stress,
            "damage": s.damage[o],
            "material": s.mat[o],
            "mass": s.mass[o],
            "e": s.e[o],
            "id": s.id[o],
            "S": s.S[o],
            "eps_p": s.eps_p[o],
            "burn": s.burn[o],
            "c": s.c[o],
            "h": s.h[o],
        }

    def get_state(self) -> dict:
        """Fields, rates and the neighbour-build positions in the solver's own particle
        order (``id`` gives the stable ids), so that set_state resumes bit-for-bit."""
        s = self.state
        out = {k: getattr(s, k).copy() for k in s.array_names(scratch=False)}
        out.update(
            dim=s.dim,
            nsv=s.nsv,
            time=self.time,
            step_count=self.step_count,
            materials=",".join(self.table.names),
            x_build=self._x_build.copy(),
            h_build=self._h_build.copy(),
        )
        for k, load in enumerate(self.loads):  # loads that carry state (venting holes)
            if hasattr(load, "get_state"):
                out.update({f"load{k}_{n}": v for n, v in load.get_state().items()})
        return out

    def set_state(self, state: dict) -> None:
        names = ",".join(self.table.names)
        if str(state.get("materials", names)) != names:
            raise ValueError(f"checkpoint materials {state['materials']} differ from {names}")
        self.state.load_dict(state)
        self.time = float(state["time"])
        self.step_count = int(state["step_count"])
        self._dt_cache = None
        self._x_build = np.array(state["x_build"], dtype=np.float64)
        self._h_build = np.array(state["h_build"], dtype=np.float64)
        for k, load in enumerate(self.loads):
            own = {n[len(f"load{k}_") :]: v for n, v in state.items() if n.startswith(f"load{k}_")}
            if own and hasattr(load, "set_state"):
                load.set_state(own)
        self._rebuild(positions=self._x_build)
        self._eos()  # V = m/ρ for the next step's kinematics
        # p and c as checkpointed: the step's own pressure has the damage models' tensile
        # limits, which the start-up EOS pass lacks (else a resume is not bit-identical)
        self.state.p[...] = state["p"]
        self.state.c[...] = state["c"]

    # ------------------------------------------------------------------ diagnostics
    def energies(self) -> dict[str, float]:
        """Kinetic, internal, gravitational and total energy (J, per unit thickness in 2D)
        and linear momentum (kg·m/s)."""
        s = self.state
        m = np.where((s.flags & GHOST) != 0, 0.0, s.mass)  # a ghost's share is its FEM's
        ke = 0.5 * float(np.sum(m * np.sum(s.v * s.v, axis=1)))
        ie = float(np.sum(m * s.e))
        pe = -float(np.sum(m * (s.x @ self._g))) if self._g.any() else 0.0
        return {
            "kinetic": ke,
            "internal": ie,
            "potential": pe,
            "total": ke + ie + pe,
            "momentum": (m[:, None] * s.v).sum(axis=0),
        }

    def neighbour_stats(self) -> dict[str, float]:
        """Mean list length and mean number of pairs inside the kernel support."""
        s = self.state
        n_list = np.diff(self._offsets)
        active = _active_counts(s.x, s.h, self._offsets, self._idx, self._sym_c)
        return {
            "mean_list": float(n_list.mean()) if s.n else 0.0,
            "mean_active": float(active.mean()) if s.n else 0.0,
        }


def symmetry_arrays(planes, state):
    """(sym_on (3, 2), sym_c (3, 2)) from (axis, coordinate) pairs; the side (lower or
    upper plane of that axis) is the one the particles are not beyond."""
    on = np.zeros((3, 2), dtype=np.bool_)
    coord = np.zeros((3, 2))
    for axis, c in planes:
        side = 0 if state.n == 0 or np.median(state.x[:, axis]) >= c else 1
        if on[axis, side]:
            raise ValueError(f"two symmetry planes on the same side of axis {axis}")
        on[axis, side] = True
        coord[axis, side] = c
    return on, coord


def mirror_signs() -> np.ndarray:
    """(64, 6): sign of each Voigt component of a tensor seen through mirror mask m."""
    sgn = np.ones((64, 6))
    pairs = ((0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (2, 0))
    for m in range(64):
        flip = [bool((m >> (2 * k)) & 3) for k in range(3)]
        for i, (p, q) in enumerate(pairs):
            if flip[p] != flip[q]:
                sgn[m, i] = -1.0
    return sgn


@numba.njit(parallel=True, cache=True)
def _active_counts(x, h, offsets, idx, sym_c):
    n, d = x.shape
    out = np.zeros(n, dtype=np.int64)
    for a in numba.prange(n):
        for k in range(offsets[a], offsets[a + 1]):
            braw = idx[k]
            m = braw // n
            b = braw - m * n
            r2 = 0.0
            for j in range(d):
                xb = x[b, j]
                bits = (m >> (2 * j)) & 3
                if bits:
                    xb = 2.0 * sym_c[j, bits - 1] - xb
                r2 += (x[a, j] - xb) ** 2
            hb = h[a] + h[b]
            if r2 < hb * hb:
                out[a] += 1
    return out
