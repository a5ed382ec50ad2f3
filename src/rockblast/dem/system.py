"""The DEM as a System of rockblast.simulation (phases kick_drift/update/forces/kick).

Central-difference (velocity Verlet) step of size dt: v½ = vⁿ + ½dt aⁿ, xⁿ⁺¹ = xⁿ + dt v½,
the contact forces from xⁿ⁺¹ and the half-step velocities (the dashpots and the friction
spring's increment ξ += v_t dt see v½), vⁿ⁺¹ = v½ + ½dt aⁿ⁺¹; the same for ω and θ.
The step is a fraction of the shortest contact time t_c = π √(m*/k_n) of a pair of the
lightest discs (m* = m/2) — 1/25 by default; explicit linear contacts need a few tens of
steps per contact (O'Sullivan & Bray 2004, "Selecting a suitable time step for discrete
element simulations that use the central difference time integration scheme", Eng.
Computations 21:278–303).

Energy bookkeeping (``energies``): kinetic ½mv² + ½Iω², potential −m g·x of the free
discs, stored spring energy, and the work dissipated by the dashpots and by friction and
rolling slip since the start (air drag, when a disc has a drag factor, is booked with the
dashpots); their sum is constant up to the time-integration error.
The dashpots' work is booked as the leapfrog does it: over a step the kinetic energy
changes by exactly dt Σ ½(Fⁿ + Fⁿ⁺¹)·½(vⁿ + vⁿ⁺¹), so the dashpot share F_d of the forces
(and torques) is booked with that same product; the slip work is rockblast.dem.contact's.
"""

from __future__ import annotations

import numpy as np

from rockblast.dem import kernels
from rockblast.dem.loop import advance
from rockblast.dem.state import ContactParams, DiscState, pair_table
from rockblast.dem.walls import Walls, empty
from rockblast.errors import InputError, InstabilityError

DT_FRACTION = 1.0 / 25.0


class DEMSystem:
    """Discs ``state`` with contact ``params``, rigid ``walls`` and ``gravity``."""

    # the contacts see vⁿ⁺¹ predicted (for the dashpots); False: the drift velocity v½,
    # which makes the spring increments the displacement of the step (no dashpot lag then)
    predict_velocity = True

    def __init__(
        self,
        state: DiscState,
        params: ContactParams,
        walls: Walls | None = None,
        gravity=(0.0, -9.81),
        dt_fraction: float = DT_FRACTION,
        time: float = 0.0,
        name: str = "dem",
        loads=(),
        groups=None,
    ):
        self.name = name
        # external loads (rockblast.dem.expansion, .viscous, .servo): each adds forces at
        # t_new in the force phase; their work on the discs is booked in ``load_work``
        self.loads = list(loads)
        self.load_work = np.zeros(len(self.loads))
        self._load_f = [np.zeros((state.n, 2)) for _ in self.loads]
        self._old_load_f = None
        self.state = state
        self.params = params
        self.walls = empty() if walls is None else walls
        self.gravity = np.asarray(gravity, float)
        self.dt_fraction = float(dt_fraction)
        self.time = float(time)
        self.step_count = 0
        # contact groups (a layered rock): ``groups`` a ContactParams per group, the discs'
        # ``state.group`` indexing it; ``params`` is the first group's (rockblast.dem.kernels)
        self.groups = [params] if groups is None else list(groups)
        self._par = pair_table(self.groups)
        if state.n and int(state.group.max()) >= len(self.groups):
            raise InputError("group", int(state.group.max()), f"only {len(self.groups)} groups")
        self._inv_m = state.inv_mass
        self._inv_i = state.inv_inertia
        self._cell = kernels.cell_size(state.r)
        self._wall_arrays = (self.walls.a, self.walls.b, self.walls.corner)
        z, zi = np.zeros(0), np.zeros(0, np.int64)
        self.pairs, self.pair_xi, self.pair_mk = zi, z, z
        self.wall_keys, self.wall_xi, self.wall_mk = zi, z, z
        self.dissipated = np.zeros(2)  # dashpots, friction + rolling slip (J per m in 2D)
        self.stored = 0.0
        self.acc = np.zeros((state.n, 2))
        self.alpha = np.zeros(state.n)
        self.fd, self.td = np.zeros((state.n, 2)), np.zeros(state.n)  # dashpot shares
        self._old = None
        self._dt = 0.0
        self._moving = self._active = None
        self._flags(self.time)
        self.forces(self.time)

    def _flags(self, t):
        s = self.state
        self._active = (s.t_start <= t).astype(np.uint8)
        self._moving = self._active.astype(bool) & ~s.fixed

    # ---------------------------------------------------------------- System protocol
    def stable_dt(self) -> float:
        free = ~self.state.fixed
        if not free.any():
            return np.inf
        m = float(self.state.mass[free].min())
        return self.dt_fraction * np.pi * np.sqrt(0.5 * m / self.max_kn)

    @property
    def max_kn(self) -> float:
        """The stiffest contact's k_n (N/m) of the contact table."""
        return float(self._par[..., 0].max())

    def disc_kn(self) -> np.ndarray:
        """Each disc's k_n with a wall (its group's, par[g, g]) (n,)."""
        g = self.state.group
        return self._par[g, g, 0]

    def kick_drift(self, dt: float) -> None:
        s = self.state
        self._flags(self.time)
        mv = self._moving
        self._old = (s.v.copy(), s.w.copy(), self.fd, self.td)
        self._old_load_f = self._load_f
        s.v[mv] += 0.5 * dt * self.acc[mv]
        s.w[mv] += 0.5 * dt * self.alpha[mv]
        s.x[mv] += dt * s.v[mv]
        s.theta[mv] += dt * s.w[mv]
        self._dt = dt

    def update(self, dt: float, t_new: float) -> None:
        """Rigid discs have no constitutive update."""

    def forces(self, t_new: float) -> None:
        s, dt = self.state, self._dt
        f, fd = np.zeros((s.n, 2)), np.zeros((s.n, 2))
        tq, td = np.zeros(s.n), np.zeros(s.n)
        en = np.zeros(2)
        if s.n:
            # velocities at tⁿ⁺¹ predicted with the old accelerations, vⁿ⁺¹ ≈ v½ + ½dt aⁿ:
            # the dashpots then act with the velocity the force is applied with (a lag of
            # half a step, v½, would add an O(dt) damping error)
            lead = 0.5 * dt if self.predict_velocity else 0.0
            v = s.v + lead * self.acc * self._moving[:, None]
            w_ = s.w + lead * self.alpha * self._moving
            keys = kernels.find_pairs(s.x, s.r, self._active, self._cell)
            self.pair_xi, self.pair_mk = kernels.pair_forces(
                s.x, v, w_, s.r, self._inv_m, self._inv_i, keys, self.pairs,
                self.pair_xi, self.pair_mk, self._par, s.group, dt, f, tq, fd, td, en,
            )  # fmt: skip
            self.pairs = keys
            if self.walls.n:
                w = self.walls
                wk = kernels.find_wall_contacts(
                    s.x, s.r, self._active, w.a, w.b, w.corner, w.before, w.after
                )
                self.wall_xi, self.wall_mk = kernels.wall_forces(
                    s.x, v, w_, s.r, self._inv_m, self._inv_i, self._wall_arrays, wk,
                    self.wall_keys, self.wall_xi, self.wall_mk, self._par, s.group, dt, f, tq, fd,
                    td, en,
                )  # fmt: skip
                self.wall_keys = wk
            # air drag (a = −½ k |v| v) joins the dissipative forces booked with the dashpots
            drag = -0.5 * (s.drag * s.mass * np.hypot(v[:, 0], v[:, 1]))[:, None] * v
            drag[~self._moving] = 0.0
            f += drag
            fd += drag
            self._apply_loads(t_new, v, f)
            self._more_forces(dt, f, tq, fd, td, v, w_)
        self.dissipated[1] += en[0]
        self.stored = float(en[1])
        self.fd, self.td = fd, td
        free = ~s.fixed
        self.acc[:] = 0.0
        self.alpha[:] = 0.0
        self.acc[free] = f[free] * self._inv_m[free, None] + self.gravity
        self.alpha[free] = tq[free] * self._inv_i[free]

    def _apply_loads(self, t_new, v, f) -> None:
        """Each load's ``apply(system, t, v, out)`` adds its forces (n, 2) to ``out``;
        ``v`` the velocities the contacts see (before local damping, which then acts on
        the whole unbalanced force, PFC's way)."""
        self._load_f = []
        for load in self.loads:
            out = np.zeros((self.state.n, 2))
            load.apply(self, t_new, v, out)
            out[~self._moving] = 0.0
            f += out
            self._load_f.append(out)

    def _more_forces(self, dt, f, tq, fd, td, v, w) -> None:
        """Hook for forces beyond contacts and drag (rockblast.dem.bonded adds bonds and
        local damping): ``v``, ``w`` the velocities predicted at the force time."""

    def kick(self, dt: float) -> None:
        s, mv = self.state, self._moving
        s.v[mv] += 0.5 * dt * self.acc[mv]
        s.w[mv] += 0.5 * dt * self.alpha[mv]
        if self._old is not None:
            v0, w0, fd0, td0 = self._old
            work = np.sum((fd0 + self.fd)[mv] * (v0 + s.v)[mv]) + np.sum(
                (td0 + self.td)[mv] * (w0 + s.w)[mv]
            )
            self.dissipated[0] -= 0.25 * dt * work
            # the loads' work booked with the leapfrog's product, as the dashpots'
            for k, (f0, f1) in enumerate(zip(self._old_load_f, self._load_f, strict=True)):
                self.load_work[k] += 0.25 * dt * np.sum((f0 + f1)[mv] * (v0 + s.v)[mv])
        self.time += dt
        self.step_count += 1

    def step(self, dt: float) -> None:
        """One whole step (a lone DEM, outside a Simulation)."""
        self.kick_drift(dt)
        self.update(dt, self.time + dt)
        self.forces(self.time + dt)
        self.kick(dt)

    def advance(self, nsteps: int, dt: float) -> None:
        """``nsteps`` steps in one compiled call (rockblast.dem.loop; same as ``step``);
        with loads, step by step (the compiled loop knows no loads)."""
        if self.loads:
            return self._step_loop(nsteps, dt)
        s, w = self.state, self.walls
        en = np.array([self.dissipated[0], self.dissipated[1], self.stored])
        hist = (self.pairs, self.pair_xi, self.pair_mk, self.wall_keys, self.wall_xi, self.wall_mk)
        st = (s.x, s.v, s.w, s.theta, self.acc, self.alpha, self.fd, self.td)
        walls = (w.a, w.b, w.corner, w.before, w.after)
        self.time, hist = advance(
            int(nsteps), float(dt), self.time, st, self._inv_m, self._inv_i, s.t_start,
            s.fixed, s.r, s.drag * s.mass, self._cell, self.gravity, self._par, s.group, walls,
            hist, en,
        )  # fmt: skip
        self.pairs, self.pair_xi, self.pair_mk, self.wall_keys, self.wall_xi, self.wall_mk = hist
        self.dissipated[:] = en[:2]
        self.stored = float(en[2])
        self.step_count += int(nsteps)
        self._dt = float(dt)
        self._flags(self.time)

    def _step_loop(self, nsteps: int, dt: float) -> None:
        for _ in range(int(nsteps)):
            self.step(dt)

    def check(self) -> None:
        bad = self.state.non_finite()
        if bad:
            raise InstabilityError(
                self.time, self.step_count, bad, [], "DEM discs with a non-finite state"
            )

    def fields(self) -> dict[str, np.ndarray]:
        s = self.state
        return {
            "x": s.x.copy(),
            "v": s.v.copy(),
            "w": s.w.copy(),
            "theta": s.theta.copy(),
            "r": s.r.copy(),
            "mass": s.mass.copy(),
            "active": self._active.astype(bool),
        }

    _ARRAYS = ("x", "v", "w", "theta")
    _HISTORY = ("pairs", "pair_xi", "pair_mk", "wall_keys", "wall_xi", "wall_mk")

    def get_state(self) -> dict:
        out = {k: getattr(self.state, k).copy() for k in self._ARRAYS}
        out.update({k: getattr(self, k).copy() for k in self._HISTORY})
        out.update(acc=self.acc.copy(), alpha=self.alpha.copy(), dissipated=self.dissipated.copy())
        out.update(fd=self.fd.copy(), td=self.td.copy())
        out.update(time=self.time, step_count=self.step_count, stored=self.stored, dt=self._dt)
        # the contact lists change length as contacts form and open (run/checkpoint.py)
        out["variable_length"] = np.array(self._HISTORY, dtype=str)
        if self.loads:  # keyed by position: a checkpoint tree stores dicts, not lists of them
            out["loads"] = {str(k): load.get_state() for k, load in enumerate(self.loads)}
            out["load_f"] = {str(k): a.copy() for k, a in enumerate(self._load_f)}
            out["load_work"] = self.load_work.copy()
        return out

    def set_state(self, state: dict) -> None:
        for k in self._ARRAYS:
            getattr(self.state, k)[...] = state[k]
        for k in self._HISTORY:
            setattr(self, k, np.array(state[k]))
        self.acc[...], self.alpha[...] = state["acc"], state["alpha"]
        self.fd, self.td = np.array(state["fd"], float), np.array(state["td"], float)
        self.dissipated = np.array(state["dissipated"], float)
        self.time, self.step_count = float(state["time"]), int(state["step_count"])
        self.stored, self._dt = float(state["stored"]), float(state["dt"])
        saved = state.get("loads", {})
        for k, load in enumerate(self.loads):
            load.set_state(saved[str(k)] if isinstance(saved, dict) else saved[k])
        if self.loads:
            lf = state["load_f"]
            lf = [lf[str(k)] for k in range(len(self.loads))] if isinstance(lf, dict) else lf
            self._load_f = [np.array(a, float) for a in lf]
            self.load_work = np.array(state["load_work"], float)
        self._flags(self.time)

    # ---------------------------------------------------------------- bookkeeping
    def kinetic_energy(self) -> float:
        s, mv = self.state, self._moving
        lin = 0.5 * np.sum(s.mass[mv] * np.sum(s.v[mv] ** 2, axis=1))
        rot = 0.5 * np.sum(np.where(s.rotates[mv], s.inertia[mv], 0.0) * s.w[mv] ** 2)
        return float(lin + rot)

    def energies(self) -> dict[str, float]:
        s, mv = self.state, self._moving
        pot = -float(np.sum(s.mass[mv] * (s.x[mv] @ self.gravity)))
        out = {
            "kinetic": self.kinetic_energy(),
            "potential": pot,
            "stored": self.stored,
            "damping": float(self.dissipated[0]),
            "friction": float(self.dissipated[1]),
        }
        if self.loads:
            out["loads"] = -float(self.load_work.sum())  # minus the work the loads did
        out["total"] = sum(out.values())
        return out
