"""The explicit Lagrangian FEM system: a mesh of one-point quads (plane strain) or hexes.

Implements :class:`rockblast.simulation.system.System` (phases kick_drift, update,
forces, kick) and, through :meth:`FEMSystem.step`, the run loop's
:class:`rockblast.run.protocol.Solver`. Public arrays a coupling may use (views that
stay valid for the system's life: set_state copies into them):

* nodes: ``x``, ``v``, ``acc`` (nnode, dim); ``mass`` (nnode,) lumped row-sum mass
  m_a = ρ0∫N_a dV (add coupled mass with :meth:`add_nodal_mass` once, at set-up);
  ``force`` (nnode, dim) the total nodal force of the last :meth:`forces` call. A
  coupling adds its forces with :meth:`apply_external`, which keeps acc = force/mass;
* elements: ``conn``, ``rho``, ``p``, ``q`` (bulk viscosity), ``S`` (deviatoric Voigt xx,
  yy, zz, xy, yz, zx), ``sig`` = S − (p + q)I, ``c`` (EOS sound speed), ``damage``,
  ``eps_p``, ``e``, ``mat``, ``vol``, ``alive`` (False once eroded);
* :meth:`locate`, :meth:`interpolate` and :meth:`spread` (its transpose) for points in
  elements.

The material update is :func:`rockblast.materials.point_update.material_point_update`,
the one SPH uses, fed by the element's strain rate and spin, ρ = m_e/V (exact) and the
bulk-viscosity heating; the table is :class:`rockblast.materials.table.MaterialTable`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from rockblast.errors import InputError, InstabilityError
from rockblast.fem import kernels as K
from rockblast.fem import locate as L
from rockblast.fem.boundary import Dashpots, FacePressure
from rockblast.fem.hexa import hex_forces, hex_kinematics
from rockblast.fem.mass import lumped_mass
from rockblast.fem.mesh import Mesh
from rockblast.fem.quad import (
    HG_NONE,
    HG_STIFFNESS,
    HG_VISCOUS,
    n_chunks,
    quad_forces,
    quad_kinematics,
)
from rockblast.materials.table import RHO0, MaterialTable

_HG = {"none": HG_NONE, "viscous": HG_VISCOUS, "stiffness": HG_STIFFNESS}
_REASONS = {
    1: "non-finite value (NaN/Inf) in an element or its nodes",
    2: "non-positive element volume (inverted element)",
}
ELEMENT_ARRAYS = (
    "rho",
    "e",
    "S",
    "p",
    "q",
    "c",
    "eps_p",
    "sv",
    "damage",
    "burn",
    "w_plastic",
    "alive",
    "vol",
    "vol_mid",
    "lmid",
    "rate",
    "spin",
    "bb",
    "q_hg",
    "e_hg",
    "sig",
)
NODE_ARRAYS = ("x", "v", "acc", "force", "mass", "fixed", "v_fixed")


@dataclass
class FEMConfig:
    """Numerical options (SI). hourglass "stiffness" (default), "viscous" or "none" with
    coefficient κ; bulk viscosity C0 (quadratic) and C1 (linear); erosion None, "eps_p" or
    "damage" with its limit; ``axisymmetric`` (2D only): x is the radius r ≥ 0, y the
    axis z, per radian, hoop strain in the zz slot."""

    cfl: float = 0.8
    hourglass: str = "stiffness"
    hourglass_coef: float = 0.05
    bulk_c0: float = 1.5
    bulk_c1: float = 0.06
    gravity: tuple = ()
    erosion: str | None = None
    erosion_limit: float = 1.0
    threads: int | None = None
    axisymmetric: bool = False

    def __post_init__(self):
        if self.hourglass not in _HG:
            raise InputError("fem.hourglass", self.hourglass, f"must be one of {sorted(_HG)}")
        if self.erosion not in (None, "eps_p", "damage"):
            raise InputError("fem.erosion", self.erosion, "must be None, 'eps_p' or 'damage'")
        for k in ("cfl", "hourglass_coef", "bulk_c0", "bulk_c1", "erosion_limit"):
            if not getattr(self, k) >= 0.0:
                raise InputError(f"fem.{k}", getattr(self, k), "must be ≥ 0")


class FEMSystem:
    """``FEMSystem(mesh, materials, config)``: materials a MaterialTable or a list of
    Material / SolverMaterial objects indexed by ``mesh.mat``; ``e0`` initial specific
    energy, ``v0`` initial nodal velocity (scalars or arrays)."""

    def __init__(
        self,
        mesh: Mesh,
        materials,
        config: FEMConfig | None = None,
        name: str = "fem",
        time: float = 0.0,
        e0=0.0,
        v0=None,
    ):
        self.mesh = mesh
        self.name = name
        self.config = cfg = config or FEMConfig()
        self.table = t = (
            materials if isinstance(materials, MaterialTable) else MaterialTable(materials)
        )
        if cfg.threads:
            numba.set_num_threads(int(cfg.threads))
        if int(mesh.mat.max()) >= t.nmat:
            raise InputError("mesh.mat", int(mesh.mat.max()), "material id beyond the table")
        self.time, self.step_count, self.dim = float(time), 0, mesh.dim
        self.axi = bool(cfg.axisymmetric)
        if self.axi and (mesh.dim != 2 or mesh.x[:, 0].min() < 0.0):
            raise InputError("fem.axisymmetric", True, "needs a 2D mesh in x = r ≥ 0")
        # x0: the reference positions are the mesh's own (not copied: 24 B a node; the
        # moving positions are self.x)
        self.conn, self.mat, self.x0 = mesh.conn, mesh.mat, mesh.x
        ne, nn, d = mesh.nelem, mesh.nnode, mesh.dim
        self.x = mesh.x.copy()
        self.v = (
            np.zeros((nn, d))
            if v0 is None
            else np.array(np.broadcast_to(v0, (nn, d)), dtype=np.float64)
        )
        self.acc, self.force = np.zeros((nn, d)), np.zeros((nn, d))
        self.fixed, self.v_fixed = np.zeros((nn, d), dtype=np.bool_), np.zeros((nn, d))
        nen, nmode = mesh.conn.shape[1], (1 if d == 2 else 4)
        for k, shape in (
            ("e", ()),
            ("p", ()),
            ("q", ()),
            ("c", ()),
            ("eps_p", ()),
            ("damage", ()),
            ("burn", ()),
            ("w_plastic", ()),
            ("vol", ()),
            ("S", (6,)),
            ("sig", (6,)),
            ("rate", (6,)),
            ("spin", (3,)),
            ("bb", ()),
            ("q_hg", (d, nmode)),
            ("e_hg", ()),
            ("cp", ()),
            ("vol_mid", ()),
            ("lmid", ()),
            ("sv", (t.nsv,)),
        ):
            setattr(self, k, np.zeros((ne,) + shape))
        self.fe = np.zeros((ne, nen, d))
        self.alive = np.ones(ne, dtype=np.bool_)
        self.t_light = np.full(ne, np.inf)
        self.e[:] = e0
        rho0 = t.props[self.mat, RHO0]
        if not np.all(rho0 > 0.0):
            raise InputError("materials", t.names, "every FEM material needs an EOS density")
        self._kin, self._frc = (
            (quad_kinematics, quad_forces) if d == 2 else (hex_kinematics, hex_forces)
        )
        self._kin(
            self.x,
            self.v,
            self.conn,
            0.0,
            self.rate,
            self.spin,
            self.vol,
            self.vol_mid,
            self.lmid,
            n_chunks(ne),
            self.axi,
        )
        self.vol0 = self.vol.copy()
        self.emass = rho0 * self.vol0
        self.rho = rho0.copy()
        self.length = self.lmid.copy()
        self.mass = lumped_mass(self.x0, self.conn, rho0, self.axi)
        # slots of the element-node force table, node by node (CSR); int32 where they fit
        # (32 B an element saved on hexes)
        self._node_ptr = np.concatenate(
            [[0], np.cumsum(np.bincount(self.conn.ravel(), minlength=nn))]
        ).astype(np.int64)
        self._node_slot = np.empty(self.conn.size, np.int32 if self.conn.size < 2**31 else np.int64)
        K.node_slots(self.conn, self._node_ptr, self._node_slot)
        self._g = np.zeros(d)
        if len(cfg.gravity):
            self._g[:] = cfg.gravity
        self.dashpots: list[Dashpots] = []
        self.loads: list = []  # objects with apply(x, t, force), e.g. FacePressure
        self.eroded_mass = self.work_external = 0.0
        self._dt_last, self._dt_cache = 0.0, None
        self._eos()
        self.forces(self.time)

    # ------------------------------------------------------------------ set-up
    def fix(self, nodes, components=None, velocity=0.0) -> None:
        """Prescribe the velocity of ``components`` (default all) of ``nodes`` (an index
        array or a node-set name)."""
        nodes = self._nodes(nodes)
        comps = range(self.dim) if components is None else np.atleast_1d(components)
        for k in comps:
            self.fixed[nodes, k] = True
            self.v_fixed[nodes, k] = np.broadcast_to(velocity, nodes.shape)
            self.v[nodes, k] = self.v_fixed[nodes, k]

    def add_dashpots(self, faces) -> Dashpots:
        """Lysmer–Kuhlemeyer dashpots on faces (a face-set name or a face array)."""
        dp = Dashpots(self.x0, self.conn, self._faces(faces), self.axi)
        self.dashpots.append(dp)
        return dp

    def add_pressure(self, faces, pressure) -> FacePressure:
        """Pressure p (Pa, or a function of time) on faces (a face-set name or array)."""
        load = FacePressure(self._faces(faces), pressure, self.axi)
        self.loads.append(load)
        return load

    def add_nodal_mass(self, nodes, m) -> None:
        """mass[nodes] += m (a coupling's tied mass, once at set-up); acc follows."""
        np.add.at(self.mass, np.asarray(nodes, dtype=np.int64), m)
        self.acc[:] = self.force / self.mass[:, None]

    def apply_external(self, nodal_forces) -> None:
        """force += nodal_forces (nnode, dim), acc = force/mass; call after forces() (a
        coupling's after_forces). Its work enters ``work_external``."""
        f = np.asarray(nodal_forces, dtype=np.float64)
        self.force += f
        self.acc[:] = self.force / self.mass[:, None]
        self.work_external += self._dt_last * float(np.sum(f * self.v))

    def _nodes(self, nodes) -> np.ndarray:
        if isinstance(nodes, str):
            if nodes not in self.mesh.node_sets:
                raise InputError("fem.node_set", nodes, "no node set of that name")
            return self.mesh.node_sets[nodes]
        return np.asarray(nodes, dtype=np.int64)

    def _faces(self, faces) -> np.ndarray:
        if isinstance(faces, str):
            if faces not in self.mesh.face_sets:
                raise InputError("fem.face_set", faces, "no face set of that name")
            return self.mesh.face_sets[faces]
        return np.asarray(faces, dtype=np.int64)

    # ------------------------------------------------------------------ phases
    def _eos(self) -> None:
        t = self.table
        K.eos_pass(
            self.time,
            self.rho,
            self.e,
            self.S,
            self.p,
            self.q,
            self.c,
            self.damage,
            self.burn,
            self.t_light,
            self.length,
            self.mat,
            t.eos_id,
            t.eos_par,
            t.props,
            self.sig,
        )

    def stable_dt(self) -> float:
        if self._dt_cache is None:
            cfg = self.config
            K.p_wave_speed(self.rho, self.c, self.damage, self.mat, self.table.props, self.cp)
            self._dt_cache = cfg.cfl * float(
                K.stable_dt(
                    self.dim,
                    self.bb,
                    self.rate,
                    self.cp,
                    self.c,
                    self.alive,
                    cfg.bulk_c0,
                    cfg.bulk_c1,
                    n_chunks(self.conn.shape[0]),
                )
            )
        return self._dt_cache

    def kick_drift(self, dt: float) -> None:
        K.kick_drift(dt, self.x, self.v, self.acc, self.fixed, self.v_fixed)

    def update(self, dt: float, t_new: float) -> None:
        t, cfg = self.table, self.config
        self._kin(
            self.x,
            self.v,
            self.conn,
            dt,
            self.rate,
            self.spin,
            self.vol,
            self.vol_mid,
            self.lmid,
            n_chunks(self.conn.shape[0]),
            self.axi,
        )
        K.constitutive(
            self.lmid,
            dt,
            t_new,
            self.rate,
            self.spin,
            self.vol,
            self.vol_mid,
            self.emass,
            self.rho,
            self.e,
            self.S,
            self.p,
            self.q,
            self.c,
            self.eps_p,
            self.sv,
            self.damage,
            self.burn,
            self.t_light,
            self.length,
            self.mat,
            self.alive,
            t.eos_id,
            t.eos_par,
            t.strength_id,
            t.strength_par,
            t.failure_id,
            t.failure_par,
            t.props,
            cfg.bulk_c0,
            cfg.bulk_c1,
            self.w_plastic,
            self.sig,
        )
        if cfg.erosion is not None:
            self._erode()
        self._dt_last = dt

    def _erode(self) -> None:
        """Elements whose effective plastic strain or damage reached the limit stop
        carrying stress and leave the stable step; their mass stays on the nodes."""
        val = self.eps_p if self.config.erosion == "eps_p" else self.damage
        new = self.alive & (val >= self.config.erosion_limit)
        if new.any():
            self.alive[new] = False
            for arr in (self.S, self.sig, self.q_hg):
                arr[new] = 0.0
            self.p[new] = self.q[new] = 0.0
            self.eroded_mass += float(self.emass[new].sum())

    def forces(self, t_new: float) -> None:
        cfg, dt = self.config, self._dt_last
        K.p_wave_speed(self.rho, self.c, self.damage, self.mat, self.table.props, self.cp)
        self._frc(
            self.x,
            self.v,
            self.conn,
            self.sig,
            self.vol,
            self.rho,
            self.cp,
            self.alive,
            _HG[cfg.hourglass],
            cfg.hourglass_coef,
            dt,
            self.q_hg,
            self.e_hg,
            self.fe,
            self.bb,
            n_chunks(self.conn.shape[0]),
            self.axi,
        )
        K.gather(self.fe.reshape(-1, self.dim), self._node_ptr, self._node_slot, self.force)
        if self.loads or self._g.any():  # no node-sized temporaries when there is none
            ext = np.zeros_like(self.force)
            if self._g.any():
                ext += self.mass[:, None] * self._g
            for load in self.loads:
                load.apply(self.x, t_new, ext)
            self.work_external += dt * float(np.sum(ext * self.v))
            self.force += ext
        for dp in self.dashpots:
            dp.apply(
                self.v, self.rho, self.c, self.damage, self.mat, self.table.props, self.force, dt
            )
        np.divide(self.force, self.mass[:, None], out=self.acc)

    def kick(self, dt: float) -> None:
        K.kick(dt, self.v, self.acc, self.fixed, self.v_fixed)
        self.time += dt
        self.step_count += 1
        self._dt_cache = None

    def step(self, dt: float) -> None:
        """One whole step on its own (the run loop's Solver protocol)."""
        t_new = self.time + dt
        self.kick_drift(dt)
        self.update(dt, t_new)
        self.forces(t_new)
        self.kick(dt)

    # ------------------------------------------------------------------ queries
    def check(self) -> None:
        code = K.bad_elements(
            self.x, self.v, self.conn, self.vol, self.rho, self.e, self.p, self.S, self.alive
        )
        bad = np.nonzero(code)[0]
        if bad.size:
            reason = "; ".join(sorted({_REASONS[int(c)] for c in code[bad]}))
            raise InstabilityError(
                self.time,
                self.step_count,
                bad.tolist(),
                [self.table.names[m] for m in self.mat[bad]],
                f"{self.name}: {reason} (element ids listed)",
            )

    def locate(self, points):
        """(elem, xi) of points in the current mesh (elem −1 outside)."""
        return L.locate(self.x, self.conn, points)

    def interpolate(self, elem, xi, nodal_array):
        """Shape-function interpolation of a nodal array at (elem, xi)."""
        return L.interpolate(self.conn, elem, xi, nodal_array)

    def spread(self, elem, xi, point_values):
        """Point forces (or masses) at (elem, xi) shared to the nodes by N_a(ξ): an
        (nnode, …) array for :meth:`apply_external` or :meth:`add_nodal_mass`."""
        return L.spread(
            self.conn, np.asarray(elem, dtype=np.int64), xi, point_values, self.x.shape[0]
        )

    def energies(self) -> dict[str, float]:
        """Kinetic, internal (Σ m_e e), hourglass work, dashpot-absorbed, external work,
        plastic work (J; per unit thickness in 2D) and eroded mass (kg).
        balance = kinetic + internal + hourglass + absorbed − external stays constant."""
        ke = 0.5 * float(np.sum(self.mass * np.sum(self.v * self.v, axis=1)))
        ie = float(np.sum(self.emass * self.e))
        hg = float(self.e_hg.sum())
        ab = sum(dp.absorbed for dp in self.dashpots)
        return {
            "kinetic": ke,
            "internal": ie,
            "hourglass": hg,
            "absorbed": ab,
            "external": self.work_external,
            "plastic": float(np.sum(self.emass * self.w_plastic)),
            "balance": ke + ie + hg + ab - self.work_external,
            "eroded_mass": self.eroded_mass,
        }

    def fields(self) -> dict[str, np.ndarray]:
        """Nodal ``x``, ``v``, ``acc``, ``mass`` (first axis nnode) and element ``rho``,
        ``p``, ``q``, ``stress`` = S − pI (Voigt), ``S``, ``damage``, ``eps_p``, ``e``,
        ``material``, ``volume``, ``alive`` (first axis nelem), plus ``conn``."""
        stress = self.S.copy()
        stress[:, :3] -= self.p[:, None]
        return {
            "x": self.x.copy(),
            "v": self.v.copy(),
            "acc": self.acc.copy(),
            "mass": self.mass.copy(),
            "conn": self.conn.copy(),
            "rho": self.rho.copy(),
            "p": self.p.copy(),
            "q": self.q.copy(),
            "stress": stress,
            "S": self.S.copy(),
            "damage": self.damage.copy(),
            "eps_p": self.eps_p.copy(),
            "e": self.e.copy(),
            "material": self.mat.copy(),
            "volume": self.vol.copy(),
            "alive": self.alive.copy(),
        }

    def get_state(self) -> dict:
        out = {k: getattr(self, k).copy() for k in NODE_ARRAYS + ELEMENT_ARRAYS}
        out.update(
            time=self.time,
            step_count=self.step_count,
            dt_last=self._dt_last,
            eroded_mass=self.eroded_mass,
            work_external=self.work_external,
            materials=",".join(self.table.names),
            nelem=self.conn.shape[0],
            absorbed=np.array([dp.absorbed for dp in self.dashpots]),
        )
        return out

    def set_state(self, state: dict) -> None:
        names = ",".join(self.table.names)
        if str(state.get("materials", names)) != names:
            raise ValueError(f"checkpoint materials {state['materials']} differ from {names}")
        if int(state["nelem"]) != self.conn.shape[0] or state["x"].shape != self.x.shape:
            raise ValueError("checkpoint does not match this mesh")
        for k in NODE_ARRAYS + ELEMENT_ARRAYS:
            getattr(self, k)[...] = state[k]
        self.time, self.step_count = float(state["time"]), int(state["step_count"])
        self._dt_last = float(state["dt_last"])
        self.eroded_mass = float(state["eroded_mass"])
        self.work_external = float(state["work_external"])
        for dp, a in zip(self.dashpots, np.atleast_1d(state["absorbed"]), strict=True):
            dp.absorbed = float(a)
        self._dt_cache = None
