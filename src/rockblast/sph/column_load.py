"""Borehole load with the products as a gas column (``bench.borehole_gas = "column"``).

The uniform load (:class:`rockblast.sph.borehole.BoreholeLoad`) gives every lit wall face
the one pressure of its hole. Here each hole's gas is a quasi-1D column of cells along the
hole (sph/gas_column.py: Rusanov finite volumes, JWL products), so the pressure varies
with depth, flows along the hole and drops where the gas leaves:

* Cells: the charge's extent (shallowest to deepest wall face) cut into cells of about the
  wall spacing; a face belongs to the cell holding its depth. A cell's volume is its share
  of the cavity plus what its faces have opened, V_k = V_k0 + Σ A n·(x − x0) (per hole
  that is the uniform model's lit cavity). ASSUMED: the charge and the cavity are uniform
  along the column (cell share ∝ length), exact for one full-width column.
* Lighting: a cell is lit when the detonation reaches its first face (its faces' earliest
  lighting time) and starts at the constant-volume explosion state (ρ0, e0 = E0/ρ0, at
  rest) over its whole volume; the faces take the cell's pressure through the uniform
  model's ramp. Lit and unlit cells do not exchange gas (the unreacted explosive is a wall).
* Walls: a lit cell gives up p̄ dW, dW the volume its lit faces sweep between two calls
  (sph/gas_column.work_update), so gas energy + work on the walls + vented energy equals
  the energy released. With charge scaling the gas is the slot's undiluted gas, and the
  traction (so the work on the rock) is the dilution factor times p, as in the uniform load.
* Stemming: a rigid plug of the stemming's length and density on the top cell, pushed by
  its pressure against Coulomb friction (sph/gas_column.plug_acceleration; ASSUMED μ = 0.5,
  K = 0.4); its travel adds A_p·s to the top cell. Out when it has moved its own length;
  then the top cell vents as choked outflow through the collar section.
* Damage venting (ASSUMED criterion, simple): every ``every`` seconds the rock particles
  with damage ≥ ``threshold`` are linked into clusters (neighbours closer than 0.75 (s_i +
  s_j)); a cluster holding wall particles and a particle of the free surface (within 1.5
  spacings of it at build) opens, for good, the cell of its wall particle nearest that
  surface (the crushed zone along the wall links all cells; the gas reaches the opening
  through the column). ASSUMED: the opening is the hole's section (an upper bound).
Outflow from a venting cell is choked, ṁ = Γ(γ)ρcA_v with γ = ρc²/p, and takes the
enthalpy h = e + p/ρ with it (an isentropic blow-down of the cell).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from rockblast.sph import gas_column as gc
from rockblast.sph.borehole import BoreholeLoad, choked_mass_flux

#: ASSUMED stemming friction: μ (gravel on rock, tan 27°) and K0 = 1 − sin 37°.
FRICTION, LATERAL = 0.5, 0.4


class GasColumnLoad(BoreholeLoad):
    """Wall traction from a gas column per hole (module docstring). Arguments as
    :class:`BoreholeLoad`, plus ``vent_area`` (the collar section, required: the plug's
    section and the vents'), ``perimeter`` (per hole: the plug's wall perimeter), ``cell``
    (cell length, default the wall spacing), ``friction``/``lateral`` (μ, K) and
    ``damage_vent`` (None, or a dict: ``free``, ``rock`` (particle ids), ``threshold``,
    ``every``)."""

    def __init__(
        self,
        wall,
        explosives,
        x0,
        spacing,
        factor=1.0,
        vent_area=None,
        plug_density=None,
        perimeter=None,
        cell=None,
        friction=FRICTION,
        lateral=LATERAL,
        damage_vent=None,
    ):
        if vent_area is None or plug_density is None or perimeter is None:
            raise ValueError("the gas column needs vent_area, plug_density and perimeter")
        super().__init__(wall, explosives, x0, spacing, None, factor, vent_area, plug_density)
        nh = self.cavity_volume.size
        self.perimeter = np.broadcast_to(np.asarray(perimeter, float), (nh,)).copy()
        self.mu, self.k_lat = float(friction), float(lateral)
        depth = np.asarray(wall.depth, float)
        size = float(np.median(self.spacing)) if cell is None else float(cell)
        self.dz, self.offset = np.zeros(nh), [0]
        self.face_cell = np.zeros(self.particle.size, np.int64)  # global cell index
        for k in range(nh):
            on = self.hole == k
            top, bot = float(depth[on].min()), float(depth[on].max())
            n = max(1, int(round((bot - top) / size)))
            self.dz[k] = (bot - top) / n if bot > top else 1.0
            local = np.clip(((depth[on] - top) / self.dz[k]).astype(np.int64), 0, n - 1)
            self.face_cell[on] = self.offset[-1] + local
            self.offset.append(self.offset[-1] + n)
        nc = self.offset[-1]
        self.hole_of_cell = np.repeat(np.arange(nh), np.diff(self.offset))
        share = 1.0 / np.diff(self.offset)[self.hole_of_cell]
        self.V0 = self.cavity_volume[self.hole_of_cell] * share
        self.M = self.par[self.hole_of_cell, 0] * self.charge_volume[self.hole_of_cell] * share
        self.e0 = self.par[self.hole_of_cell, 6] / self.par[self.hole_of_cell, 0]
        t_cell = np.full(nc, np.inf)
        np.minimum.at(t_cell, self.face_cell, self.t_light)
        for k in range(nh):  # a cell without faces: its neighbours' times, interpolated
            tk = t_cell[self.offset[k] : self.offset[k + 1]]
            ok = np.isfinite(tk)
            if ok.any() and not ok.all():
                idx = np.arange(tk.size)
                tk[~ok] = np.interp(idx[~ok], idx[ok], tk[ok])
        self.t_cell = t_cell
        self.plug_mass = self.plug_density * self._plug_length * self.vent_area
        self.damage_vent = damage_vent
        if damage_vent is not None:
            top_id = max(
                np.max(damage_vent["free"], initial=0),
                np.max(damage_vent["rock"], initial=0),
                self.particle.max(initial=0),
            )
            self._free = np.zeros(int(top_id) + 1, bool)
            self._free[np.asarray(damage_vent["free"], np.int64)] = True
            self._rock = np.zeros_like(self._free)
            self._rock[np.asarray(damage_vent["rock"], np.int64)] = True
        # state
        self.m, self.P, self.E = np.zeros(nc), np.zeros(nc), np.zeros(nc)
        self.lit = np.zeros(nc, bool)
        self.open = np.zeros(nc, bool)  # vented through damage
        self.t_open = np.full(nc, np.nan)  # when (and where) damage opened a cell
        self.ejected = np.zeros(nh, bool)
        self.budget = np.zeros((nh, 4))  # released, wall work, vented mass, vented energy
        self.x_prev = self.x0.copy()
        self.t_check = -np.inf

    # ---------------------------------------------------------------- geometry, pressures
    def volumes(self, x_wall):
        """Per cell: the geometric volume V_k0 + Σ A n·(x − x0) of its faces, and the gas's
        volume (the top cell's with the plug's travel A_p·min(s, L_s)); ASSUMED floor
        0.5 V_k0 (a closing cavity, as the uniform load's V ≥ 0.5)."""
        opening = self.area * np.einsum("ij,ij->i", x_wall - self.x0, self.normal)
        geo = self.V0 + np.bincount(self.face_cell, opening, minlength=self.V0.size)
        gas = geo.copy()
        top = np.asarray(self.offset[:-1])
        gas[top] += self.vent_area * np.minimum(self.plug[:, 0], self._plug_length)
        return np.maximum(geo, 0.5 * self.V0), np.maximum(gas, 0.5 * self.V0)

    def cell_pressure(self, x_wall) -> np.ndarray:
        """The cells' pressures (0 where unlit), from the gas state."""
        return self._pressures(self.volumes(x_wall)[1])

    def _pressures(self, V) -> np.ndarray:
        """The cells' pressures (0 where unlit) at cell volumes ``V``."""
        p = np.zeros(self.V0.size)
        for k in range(self.cavity_volume.size):
            s = slice(self.offset[k], self.offset[k + 1])
            on = self.lit[s]
            if on.any():
                pk = gc.primitives_numpy(self.par[k], self.m[s], self.P[s], self.E[s], V[s])[3]
                p[s] = np.where(on, np.maximum(pk, 0.0), 0.0)
        return p

    def pressure(self, time: float, x_wall: np.ndarray) -> np.ndarray:
        """Face pressures (Pa) at ``time`` from the current gas state (nothing advances)."""
        f = self.ramp(time)
        p = self.cell_pressure(x_wall)
        return f * self.factor[self.hole] * p[self.face_cell]

    def vent(self, time: float, x_wall: np.ndarray, state=None) -> None:
        """Advance the gas to ``time`` with the walls at ``x_wall`` (``state``: the particle
        state, for the damage-venting check)."""
        self._advance(time, x_wall, state)

    # ---------------------------------------------------------------- the time step
    def _advance(self, time, x_wall, state=None):
        dt = 0.0 if self._t_last is None else time - self._t_last
        if self._t_last is not None and dt <= 0.0:
            return
        self._t_last = time
        f = self.ramp(time)
        new = (self.t_cell <= time) & ~self.lit
        self.m[new], self.P[new], self.E[new] = self.M[new], 0.0, self.M[new] * self.e0[new]
        np.add.at(self.budget[:, 0], self.hole_of_cell[new], self.M[new] * self.e0[new])
        self.lit |= new
        _, V_old = self.volumes(self.x_prev)
        swept = f * self.area * np.einsum("ij,ij->i", x_wall - self.x_prev, self.normal)
        dW = np.bincount(self.face_cell, swept, minlength=self.V0.size)
        p_old = self._pressures(V_old)  # the same volumes: x_prev has not moved
        for k in range(self.cavity_volume.size):  # the plugs, on the top cells' pressure
            c0 = self.offset[k]
            if self.ejected[k] or not self.lit[c0] or dt == 0.0:
                continue
            s, u = self.plug[k]
            args = (self.vent_area[k], self.plug_mass[k], self.perimeter[k])
            s, u, step = gc.plug_step(
                s, u, p_old[c0], dt, *args, self._plug_length[k], self.mu, self.k_lat
            )
            self.plug[k] = (s, u)
            dW[c0] += self.vent_area[k] * step
            self.ejected[k] = s >= self._plug_length[k]
        self.vented = self.ejected.copy()
        geo, V = self.volumes(x_wall)
        dW = np.where(self.lit & ~new, dW, 0.0)
        self.x_prev = np.array(x_wall, float)
        for k in range(self.cavity_volume.size):
            s = slice(self.offset[k], self.offset[k + 1])
            E, work = gc.work_update(
                self.par[k], self.m[s], self.E[s], self.P[s], dW[s], V_old[s], V[s]
            )
            self.E[s] = np.where(self.lit[s], E, self.E[s])
            self.budget[k, 1] += float(np.sum(np.where(self.lit[s], work, 0.0)))
            if dt > 0.0:
                self._flow(k, s, geo[s], V[s], dt)
        if state is not None and self.damage_vent is not None:
            if time >= self.t_check + float(self.damage_vent.get("every", 2e-5)):
                self.t_check = time
                self._check_damage(state)
                self.t_open[self.open & np.isnan(self.t_open)] = time

    def _flow(self, k, s, geo, V, dt):
        """Subcycled Rusanov steps of hole k's column over dt, with its vents as sinks."""
        n = geo.size
        dz = self.dz[k]
        area = np.empty(n + 1)
        area[1:-1] = 0.5 * (geo[:-1] + geo[1:]) / dz
        area[0], area[-1] = geo[0] / dz, geo[-1] / dz
        lit = self.lit[s].copy()
        link = np.zeros(n + 1, bool)
        link[1:-1] = lit[:-1] & lit[1:]
        vents = self.open[s] & lit
        vents[0] |= bool(self.ejected[k]) and lit[0]
        m, P, E = self.m[s].copy(), self.P[s].copy(), self.E[s].copy()
        par, av = self.par[k], self.vent_area[k]
        t = 0.0
        while t < dt:
            h = gc.stable_dt(par, m, P, E, V, area, lit)
            if vents.any():
                rho, u, e, p, c = gc.primitives_numpy(par, m[vents], P[vents], E[vents], V[vents])
                flux = choked_mass_flux(np.maximum(p, 1e-3), rho, rho * c * c / np.maximum(p, 1e-3))
                h = min(h, float(np.min(0.2 * m[vents] / (flux * av))))
            h = min(h, dt - t)
            gc.substep(par, m, P, E, V, area, link, lit, h)
            if vents.any():
                rho, u, e, p, c = gc.primitives_numpy(par, m[vents], P[vents], E[vents], V[vents])
                pp = np.maximum(p, 1e-3)
                flux = choked_mass_flux(pp, rho, rho * c * c / pp)
                dm = m[vents] * (1.0 - np.exp(-flux * av * h / m[vents]))
                dE = dm * (E[vents] / m[vents] + np.maximum(p, 0.0) / rho)
                P[vents] -= dm * u
                m[vents] -= dm
                E[vents] -= dE
                self.budget[k, 2] += float(dm.sum())
                self.budget[k, 3] += float(dE.sum())
            t += h
        self.m[s], self.P[s], self.E[s] = m, P, E

    def _check_damage(self, state):
        """Open the cells whose wall particles are linked to the free surface through
        damaged rock (module docstring)."""
        ids = state.id
        dmg = state.damage >= float(self.damage_vent.get("threshold", 0.9))
        inside = ids < self._rock.size
        ok = np.zeros(ids.size, bool)
        ok[inside] = self._rock[ids[inside]] & dmg[inside]
        if not ok.any():
            return
        rows = np.nonzero(ok)[0]
        x, sp = state.x[rows], state.dx0[rows]
        pairs = cKDTree(x).query_pairs(1.5 * float(sp.max()), output_type="ndarray")
        if pairs.size:
            d = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
            pairs = pairs[d <= 0.75 * (sp[pairs[:, 0]] + sp[pairs[:, 1]])]
        g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), (rows.size,) * 2)
        _, lab = connected_components(g, directed=False)
        at_free = self._free[ids[rows]]
        label_of = np.full(self._free.size, -1)
        label_of[ids[rows]] = lab
        face_lab = label_of[self.particle]
        inv = np.empty(int(ids.max()) + 1, np.int64)
        inv[ids] = np.arange(ids.size)
        wall_x = state.x[inv[self.particle]]
        for c in np.unique(lab[at_free]):
            faces = np.nonzero(face_lab == c)[0]
            if faces.size:  # the wall point of the cluster nearest the free surface
                dist = cKDTree(x[at_free & (lab == c)]).query(wall_x[faces])[0]
                self.open[self.face_cell[faces[np.argmin(dist)]]] = True

    # ---------------------------------------------------------------- SPH coupling, restart
    def apply(self, state, time: float, acc: np.ndarray) -> None:
        """Advance the gas to ``time`` and add p·n·A/m to the wall particles' accelerations."""
        inv = np.empty(int(state.id.max()) + 1, np.int64)
        inv[state.id] = np.arange(state.n)
        rows = inv[self.particle]
        x = state.x[rows]
        self._advance(time, x, state)
        p = self.pressure(time, x)
        force = (p * self.area)[:, None] * self.normal
        np.add.at(acc, rows, force / state.mass[rows, None])

    def get_state(self) -> dict:
        return {
            "m": self.m.copy(),
            "P": self.P.copy(),
            "E": self.E.copy(),
            "lit": self.lit.astype(np.int8),
            "open": self.open.astype(np.int8),
            "t_open": self.t_open.copy(),
            "ejected": self.ejected.astype(np.int8),
            "plug": self.plug.copy(),
            "budget": self.budget.copy(),
            "x_prev": self.x_prev.copy(),
            "t_last": np.nan if self._t_last is None else float(self._t_last),
            "t_check": float(self.t_check),
        }

    def set_state(self, state: dict) -> None:
        self.m, self.P, self.E = (np.array(state[k], float) for k in ("m", "P", "E"))
        self.lit = np.array(state["lit"]).astype(bool)
        self.open = np.array(state["open"]).astype(bool)
        self.t_open = np.array(state["t_open"], float)
        self.ejected = np.array(state["ejected"]).astype(bool)
        self.vented = self.ejected.copy()
        self.plug = np.array(state["plug"], float)
        self.budget = np.array(state["budget"], float)
        self.x_prev = np.array(state["x_prev"], float)
        t = float(state["t_last"])
        self._t_last = None if math.isnan(t) else t
        self.t_check = float(state["t_check"])

    def energy(self) -> np.ndarray:
        """Per hole: gas energy + wall work + vented energy − released (0 if conserved)."""
        gas = np.bincount(self.hole_of_cell, self.E, minlength=self.cavity_volume.size)
        b = self.budget
        return gas + b[:, 1] + b[:, 3] - b[:, 0]


__all__ = ["GasColumnLoad"]
