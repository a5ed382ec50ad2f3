"""Penalty contact of SPH particles on the boundary faces of an FEM mesh: sliding, separation.

Where the tie (simulation/ghosts.py) glues the near field to the far field, this coupling
lets the two touch, slide and part: rock thrown against a structure, a soil mass on a
frame, a block resting on a slab. It is the node-to-surface penalty contact of explicit
codes (Hallquist, Goudreau & Benson 1985, "Sliding interfaces with contact-impact in
large-scale Lagrangian computations", CMAME 51:107–137; Belytschko, Liu & Moran 2000,
Nonlinear Finite Elements, §10.3), with the SPH particles as the slave nodes, as Attaway,
Heinstein & Swegle (1994, "Coupling of smooth particle hydrodynamics with the finite
element method", Nucl. Eng. Des. 150:199–205) coupled SPH to finite elements.

For each particle i (mass m_i, cell size dx_i, contact radius r_i = ½dx_i) and the
closest point q = Σ w_k x_k of the nearest contact face (w_k its shape weights):

* gap           g = (x_i − q)·n − r_i, n the face's outward unit normal;
* normal force  f_n = max(0, −k_i g − c_i ġ), ġ = (v_i − Σ w_k v_k)·n: compressive only,
                so a particle leaves the surface freely (separation);
* stiffness     k_i = f_s ρ_i c_i² A_i / r_i, A_i = dx_i^(dim−1) (per metre of thickness
                in 2D): the particle's own P-wave stiffness over its contact area, scaled
                by f_s (0.1 by default, as LS-DYNA's penalty scale factor SLSFAC). Then
                ω_i = √(k_i/m_i) = √(2 f_s) c_i/dx_i, and ω_i dt ≈ 0.17 at the SPH step
                dt ≈ 0.4 dx/c: the contact needs no smaller step (ASSUMED: the face nodes
                are not much lighter than the particles, true when the elements are at
                least the particles' size);
* damping       c_i = 2ζ √(k_i m_i), ζ = 0.1 of critical by default (a contact that
                would ring at ω_i is damped within a few periods);
* friction      an elastic spring on the slip u_t accumulated while in contact,
                f_t = −k_i u_t, limited by Coulomb's |f_t| ≤ μ f_n; past the limit the
                force is μ f_n along the trial force and the spring is reset to carry it
                (Cundall & Strack 1979, as dem/contact.py). The spring is released when
                the particle leaves.

Initial overlaps (ASSUMED, as LS-DYNA's IGNORE = 1 option): a particle that starts a
little inside the surface (a lattice whose cells are not exactly square, r = ½dx is a
mean) would be shot out by a spring already compressed (κ g ≈ ρc² g/r: a strain of 3e-4
is 20 MPa in hard rock). The gap is measured from the initial overlap g0 < 0 instead, and
g0 shrinks towards zero as the particle moves out, never grows.

The particle receives f = f_n n + f_t and the face's nodes −w_k f, so linear momentum
is exchanged exactly. The energy of the contact is booked: ``stored`` (the springs,
½k g² + ½|f_t|²/k) and ``dissipated`` (damping and slip work), so that a closed system's
kinetic + internal + stored + dissipated energy is constant up to the step error.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from rockblast.errors import InputError
from rockblast.fem.boundary import face_area_vectors
from rockblast.fem.mesh import boundary_faces, orient_faces
from rockblast.simulation.ghosts import face_projection
from rockblast.sph.state import FIXED, GHOST

PENALTY_SCALE = 0.1
DAMPING_RATIO = 0.1


class PenaltyContact:
    """``PenaltyContact(sph, fem, faces=None, friction=0.0, ...)``: the free particles of
    ``sph`` (or those with stable ids ``ids``) against the boundary ``faces`` of ``fem``
    (node lists; default every boundary face of the mesh). See the module docstring."""

    def __init__(
        self,
        sph,
        fem,
        faces=None,
        friction: float = 0.0,
        penalty_scale: float = PENALTY_SCALE,
        damping_ratio: float = DAMPING_RATIO,
        ids=None,
    ):
        for field, value, ok in (
            ("contact.friction", friction, friction >= 0.0),
            ("contact.penalty_scale", penalty_scale, 0.0 < penalty_scale <= 1.0),
            ("contact.damping_ratio", damping_ratio, 0.0 <= damping_ratio <= 1.0),
        ):
            if not (np.isfinite(value) and ok):
                raise InputError(field, value, "out of range (see simulation/contact.py)")
        self.sph, self.fem = sph, fem
        self.a, self.b = sph.name, fem.name
        if faces is None:
            faces = boundary_faces(fem.conn)[0]
        else:
            faces = orient_faces(fem.conn, faces, "contact.faces")
        if faces.shape[0] == 0:
            raise InputError("contact.faces", [], "no contact face")
        self.faces = faces
        st = sph.state
        if ids is None:
            ids = st.id[(st.flags & (GHOST | FIXED)) == 0]
        self.ids = np.sort(np.asarray(ids, dtype=np.int64))
        self.mu, self.fs, self.zeta = float(friction), float(penalty_scale), float(damping_ratio)
        self.u_t = np.zeros((self.ids.size, st.x.shape[1]))  # slip springs, in id order
        self.time = float(sph.time)
        self.stored = 0.0
        self.dissipated = 0.0
        self.active = 0  # particles in contact after the last step
        self.g0 = np.zeros(self.ids.size)  # initial overlaps (≤ 0), in id order
        self.g0 = np.minimum(self.gaps()[0], 0.0)

    def gaps(self):
        """(gap g = (x − q)·n − r, face, weights, closest point q, normal n, cell size,
        rows) of the candidates in id order, g = inf where no face is in reach; the raw
        geometry, initial overlaps included."""
        st = self.sph.state
        rows = self._rows()
        dx = (st.mass[rows] / st.rho[rows]) ** (1.0 / st.x.shape[1])
        face, w, q, n = self._closest(st.x[rows], float(0.5 * dx.max()))
        g = np.where(face >= 0, np.einsum("nd,nd->n", st.x[rows] - q, n) - 0.5 * dx, np.inf)
        return g, face, w, q, n, dx, rows

    def _gaps(self):
        """:meth:`gaps` with the gap past the initial overlap, g − g0; the overlaps g0 are
        relaxed as they open."""
        g, *rest = self.gaps()
        self.g0 = np.maximum(self.g0, np.minimum(g, 0.0))
        return (g - self.g0, *rest)

    # --------------------------------------------------------------- search and laws
    def _rows(self) -> np.ndarray:
        st = self.sph.state
        inv = np.full(int(st.id.max()) + 1, -1, dtype=np.int64)
        inv[st.id] = np.arange(st.n)
        return inv[self.ids]

    def _closest(self, x: np.ndarray, r_max: float):
        """For each point: (face index, weights, closest point, outward unit normal), face
        −1 where no contact face centroid lies within a face size + 2 ``r_max`` of it."""
        fx = self.fem.x
        area = face_area_vectors(fx, self.faces)
        size = np.linalg.norm(area, axis=1).max() ** (1.0 / (x.shape[1] - 1))
        reach = size + 2.0 * r_max
        cent = fx[self.faces].mean(axis=1)
        k = min(4, self.faces.shape[0])
        dist, cand = cKDTree(cent).query(x, k=k, distance_upper_bound=reach)
        cand = np.asarray(cand).reshape(x.shape[0], -1)
        dist = np.asarray(dist).reshape(x.shape[0], -1)
        best = np.full(x.shape[0], np.inf)
        face = np.full(x.shape[0], -1, dtype=np.int64)
        w = np.zeros((x.shape[0], self.faces.shape[1]))
        for j in range(cand.shape[1]):
            ok = np.isfinite(dist[:, j])
            if not ok.any():
                continue
            f = cand[ok, j]
            wj, dj = face_projection(fx[self.faces[f]], x[ok])
            better = dj < best[ok]
            sel = np.flatnonzero(ok)[better]
            best[sel], face[sel], w[sel] = dj[better], f[better], wj[better]
        hit = face >= 0
        k_face = np.where(hit, face, 0)
        q = np.einsum("nk,nkd->nd", w, fx[self.faces[k_face]])
        n = area[k_face] / np.linalg.norm(area[k_face], axis=1)[:, None]
        return face, w, q, n

    # ------------------------------------------------------------ coupling protocol
    def after_drift(self, t_new: float) -> None:
        pass

    def after_update(self, t_new: float) -> None:
        pass

    def after_forces(self, t_new: float) -> None:
        dt = t_new - self.time
        self.time = float(t_new)
        st, fem = self.sph.state, self.fem
        g, face, w, q, n, dx, rows = self._gaps()
        x, m = st.x[rows], st.mass[rows]
        r = 0.5 * dx
        touch = (face >= 0) & (g < 0.0)
        self.u_t[~touch] = 0.0
        self.active = int(touch.sum())
        self.stored = 0.0
        if not touch.any():
            return
        i = np.flatnonzero(touch)
        ri, wi, ni, nodes = rows[i], w[i], n[i], self.faces[face[i]]
        k = self.fs * st.rho[ri] * st.c[ri] ** 2 * dx[i] ** (x.shape[1] - 1) / r[i]
        c = 2.0 * self.zeta * np.sqrt(k * m[i])
        v_rel = st.v[ri] - np.einsum("nk,nkd->nd", wi, fem.v[nodes])
        g_dot = np.einsum("nd,nd->n", v_rel, ni)
        fn = np.maximum(0.0, -k * g[i] - c * g_dot)
        v_t = v_rel - g_dot[:, None] * ni
        trial = self.u_t[i] + dt * v_t
        trial -= np.einsum("nd,nd->n", trial, ni)[:, None] * ni  # stay in the tangent plane
        ft = -k[:, None] * trial
        mag = np.linalg.norm(ft, axis=1)
        limit = self.mu * fn
        slip = mag > limit
        scale = np.where(slip, limit / np.where(mag > 0.0, mag, 1.0), 1.0)
        ft *= scale[:, None]
        self.u_t[i] = -ft / k[:, None]
        slipped = np.linalg.norm(trial - self.u_t[i], axis=1)
        # the dashpot's power c ġ² while the contact pushes (no force once f_n is clipped)
        self.dissipated += float(np.sum(c * g_dot**2 * (fn > 0.0)) * dt)
        self.dissipated += float(np.sum(limit * slipped * slip))
        self.stored = float(np.sum(0.5 * k * g[i] ** 2 + 0.5 * np.sum(ft * ft, axis=1) / k))
        f = fn[:, None] * ni + ft
        st.acc[ri] += f / m[i, None]
        nodal = np.zeros_like(fem.x)
        np.add.at(nodal, nodes.ravel(), (-wi[:, :, None] * f[:, None, :]).reshape(-1, x.shape[1]))
        fem.apply_external(nodal)

    # -------------------------------------------------------------------- state
    def energies(self) -> dict:
        return {"stored": self.stored, "dissipated": self.dissipated}

    def get_state(self) -> dict:
        return {
            "u_t": self.u_t.copy(),
            "time": self.time,
            "stored": self.stored,
            "dissipated": self.dissipated,
            "g0": self.g0.copy(),
        }

    def set_state(self, state: dict) -> None:
        self.u_t = np.asarray(state["u_t"], float).copy()
        self.time = float(state["time"])
        self.stored = float(state["stored"])
        self.dissipated = float(state["dissipated"])
        self.g0 = np.asarray(state["g0"], float).copy()
