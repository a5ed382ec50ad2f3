"""The 3D sphere DEM stepped with the 2D DEM's velocity Verlet (rockblast.dem.system).

Step of size dt: v½ = vⁿ + ½dt aⁿ, xⁿ⁺¹ = xⁿ + dt v½, the contact forces from xⁿ⁺¹ with the
velocities predicted at tⁿ⁺¹ (v½ + ½dt aⁿ: the dashpots see them, DEMSystem.
predict_velocity) and the tangential springs incremented by the step's displacement v½ dt
(rockblast.dem.sphere_contact), vⁿ⁺¹ = v½ + ½dt aⁿ⁺¹; the same for ω (α = τ/I, a sphere's
inertia being isotropic). dt is a fraction (1/25 by default) of the contact time
π√(m*/k_n) of a pair of the lightest spheres (m* = m/2; O'Sullivan & Bray 2004, Eng.
Computations 21:278–303).

Energy books (``energies``): kinetic ½mv² + ½Iω², potential −m g·x of the free spheres,
stored springs (½k_n δ² + ½k_t|ξ|² + ½|M_k|²/k_r), the dashpots' work booked with the
leapfrog's own product dt·½(F_dⁿ + F_dⁿ⁺¹)·½(vⁿ + vⁿ⁺¹) (and the same for torques), and
the friction and rolling work of rockblast.dem.sphere_contact; their sum is constant up
to the time-integration error.
"""

from __future__ import annotations

import numpy as np

from rockblast.dem import sphere_kernels as kern
from rockblast.dem.sphere_state import SphereState
from rockblast.dem.sphere_walls import Planes
from rockblast.dem.state import ContactParams, pair_table
from rockblast.errors import InputError, InstabilityError

DT_FRACTION = 1.0 / 25.0


class SphereSystem:
    """Spheres ``state`` with contact ``params`` (or a list ``groups`` of them, indexed by
    ``state.group``), plane walls ``planes`` and ``gravity`` (3,)."""

    predict_velocity = True

    def __init__(
        self,
        state: SphereState,
        params: ContactParams,
        planes: Planes | None = None,
        gravity=(0.0, 0.0, -9.81),
        dt_fraction: float = DT_FRACTION,
        groups=None,
    ):
        self.state = state
        self.groups = [params] if groups is None else list(groups)
        self._par = pair_table(self.groups)
        if int(state.group.max()) >= len(self.groups):
            raise InputError("group", int(state.group.max()), f"only {len(self.groups)} groups")
        self.planes = Planes() if planes is None else planes
        self.gravity = np.asarray(gravity, float).reshape(3)
        if not (0 < dt_fraction <= 0.5):
            raise InputError("dt_fraction", dt_fraction, "must be in (0, 0.5]")
        self.dt_fraction = float(dt_fraction)
        self.time, self.step_count = 0.0, 0
        self._inv_m, self._inv_i = state.inv_mass, state.inv_inertia
        self._moving = ~state.fixed
        self._active = np.ones(state.n, np.uint8)
        self._cell = kern.cell_size(state.r)
        # contact keys and history rows (ξ, M_k) (rockblast.dem.sphere_kernels)
        zi, z6 = np.zeros(0, np.int64), np.zeros((0, 6))
        self.pairs, self.pair_hist, self.plane_keys, self.plane_hist = zi, z6, zi, z6
        self.dissipated = np.zeros(2)  # dashpots, friction and rolling (J)
        self.stored = 0.0
        n = state.n
        self.acc, self.alpha = np.zeros((n, 3)), np.zeros((n, 3))
        self.fd, self.td = np.zeros((n, 3)), np.zeros((n, 3))
        self._old = None
        self._dt = 0.0
        self.forces()

    def stable_dt(self) -> float:
        free = ~self.state.fixed
        if not free.any():
            return np.inf
        m = float(self.state.mass[free].min())
        return self.dt_fraction * np.pi * np.sqrt(0.5 * m / float(self._par[..., 0].max()))

    def kick_drift(self, dt: float) -> None:
        s, mv = self.state, self._moving
        self._old = (s.v.copy(), s.w.copy(), self.fd, self.td)
        s.v[mv] += 0.5 * dt * self.acc[mv]
        s.w[mv] += 0.5 * dt * self.alpha[mv]
        s.x[mv] += dt * s.v[mv]
        self._dt = dt

    def forces(self) -> None:
        s, dt, n = self.state, self._dt, self.state.n
        f, fd, tq, td = (np.zeros((n, 3)) for _ in range(4))
        en = np.zeros(2)
        lead = 0.5 * dt if self.predict_velocity else 0.0
        mv = self._moving[:, None]
        v = s.v + lead * self.acc * mv
        w = s.w + lead * self.alpha * mv
        keys = kern.find_pairs(s.x, s.r, self._active, self._cell)
        vh, wh = s.v, s.w  # the drift velocities: the springs' increments
        body = (s.x, v, w, vh, wh, s.r, self._inv_m, self._inv_i)
        out = (f, tq, fd, td, en)
        self.pair_hist = kern.pair_forces(
            *body, keys, self.pairs, self.pair_hist, self._par, s.group, dt, *out
        )
        self.pairs = keys
        if self.planes.n:
            p = self.planes
            pk = kern.find_plane_contacts(s.x, s.r, self._active, p.point, p.normal)
            self.plane_hist = kern.plane_forces(
                *body, p.point, p.normal, pk, self.plane_keys, self.plane_hist, self._par,
                s.group, dt, *out,
            )  # fmt: skip
            self.plane_keys = pk
        self.dissipated[1] += en[0]
        self.stored = float(en[1])
        self.fd, self.td = fd, td
        self.acc[:] = 0.0
        self.alpha[:] = 0.0
        free = self._moving
        self.acc[free] = f[free] * self._inv_m[free, None] + self.gravity
        self.alpha[free] = tq[free] * self._inv_i[free, None]

    def kick(self, dt: float) -> None:
        s, mv = self.state, self._moving
        s.v[mv] += 0.5 * dt * self.acc[mv]
        s.w[mv] += 0.5 * dt * self.alpha[mv]
        if self._old is not None:
            v0, w0, fd0, td0 = self._old
            work = np.sum((fd0 + self.fd)[mv] * (v0 + s.v)[mv])
            work += np.sum((td0 + self.td)[mv] * (w0 + s.w)[mv])
            self.dissipated[0] -= 0.25 * dt * work
        self.time += dt
        self.step_count += 1

    def step(self, dt: float) -> None:
        """One velocity-Verlet step (module docstring)."""
        self.kick_drift(dt)
        self.forces()
        self.kick(dt)

    def advance(self, nsteps: int, dt: float) -> None:
        for _ in range(int(nsteps)):
            self.step(dt)

    def check(self) -> None:
        bad = self.state.non_finite()
        if bad:
            raise InstabilityError(self.time, self.step_count, bad, [], "spheres non-finite")

    # ---------------------------------------------------------------- bookkeeping
    def momentum(self) -> np.ndarray:
        """Σ m v of the free spheres (3,)."""
        s, mv = self.state, self._moving
        return np.sum(s.mass[mv, None] * s.v[mv], axis=0)

    def angular_momentum(self) -> np.ndarray:
        """Σ (x × m v + I ω) of the free spheres about the origin (3,)."""
        s, mv = self.state, self._moving
        orbital = np.cross(s.x[mv], s.mass[mv, None] * s.v[mv])
        return np.sum(orbital + s.inertia[mv, None] * s.w[mv], axis=0)

    def kinetic_energy(self) -> float:
        s, mv = self.state, self._moving
        lin = 0.5 * np.sum(s.mass[mv] * np.sum(s.v[mv] ** 2, axis=1))
        rot = 0.5 * np.sum(s.inertia[mv] * np.sum(s.w[mv] ** 2, axis=1))
        return float(lin + rot)

    def energies(self) -> dict[str, float]:
        s, mv = self.state, self._moving
        out = {
            "kinetic": self.kinetic_energy(),
            "potential": -float(np.sum(s.mass[mv] * (s.x[mv] @ self.gravity))),
            "stored": self.stored,
            "damping": float(self.dissipated[0]),
            "friction": float(self.dissipated[1]),
        }
        out["total"] = sum(out.values())
        return out
