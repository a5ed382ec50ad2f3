"""Tied SPH–FEM coupling through a layer of ghost particles inside the elements.

The SPH near field ends at the interface; its lattice is continued into the FEM region
by a band at least one kernel support 2h wide, whose particles are flagged ``GHOST``
(sph/state.py). Each ghost sits at fixed natural coordinates of the element that holds
it in the reference configuration (both systems are Lagrangian), so that, with the
element's shape functions N_k:

* after the drift:   x_g = Σ N_k x_k,  v_g = Σ N_k v½_k,  a_g = Σ N_k aⁿ_k
  (the ghost moves with the element; a_g only serves the predicted velocity of the
  viscous heating);
* after the update:  ρ_g, S_g, p_g, c_g, D_g of the element (one-point elements carry
  one stress), σ_g = S_g − p_g I and its artificial stress;
* after the forces:  the SPH force pass gives each ghost the force of the free particles
  on it, f_g = m_g (a_g − g) (ghost lists hold free particles only, and gravity is the
  FEM's own); f_g is spread to the element's nodes, F_k += N_k f_g.

The free particles near the interface thus see a full kernel support carrying the FEM
stress (no free-surface deficiency at the interface), and the FEM receives exactly the
opposite of what the ghosts push on the free particles, so linear momentum is conserved
to round-off (every SPH pair force is antisymmetric). This is the "SPH boundary particles
bonded to element faces" of hydrocodes (LS-DYNA's tied node-to-surface contact) in the
ghost-particle form of Fourey, Hermange, Le Touzé & Oger (2017, Comput. Phys. Commun.
217:66), written for solid–solid interfaces.

Ghost masses are only there for the SPH sums (their volume m/ρ); the momentum and energy
of the ghost band are the FEM's.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from rockblast.errors import InputError
from rockblast.fem.locate import shape_numpy
from rockblast.materials.table import AS_EPS
from rockblast.sph.state import GHOST
from rockblast.sph.update import total_and_artificial_stress


@njit(cache=True)
def _ghost_stress(rows, elem, S_e, p_e, as_eps, as_on, mat, S, p, sig, rstress):
    """σ = S − pI and the artificial stress of each ghost from its element's S and p."""
    for g in range(rows.size):
        a = rows[g]
        e = elem[g]
        for i in range(6):
            S[a, i] = S_e[e, i]
        p[a] = p_e[e]
        total_and_artificial_stress(S[a], p[a], as_eps[mat[a]], as_on, sig[a], rstress[a])


def interface_weights(fem, x_free, x_ghost):
    """(nodes (ng, k), weights (ng, k)) that put each ghost's reaction on the interface.

    The interface is the set of FEM boundary faces with free SPH particles just outside;
    each ghost's force goes to the nearest such face, at the ghost's
    orthogonal projection, with the face's shape functions (2D: linear along the edge;
    3D: bilinear on the quad face). A force spread over the element nodes of the ghost
    band instead would fail the patch test: under uniform stress the nodes behind the
    interface, whose element forces cancel, would receive part of the traction."""
    from scipy.spatial import cKDTree

    from rockblast.fem.boundary import face_area_vectors
    from rockblast.fem.mesh import boundary_faces

    faces, _ = boundary_faces(fem.conn)
    cent = fem.x[faces].mean(axis=1)
    area = face_area_vectors(fem.x, faces)
    size = np.linalg.norm(area, axis=1) ** (1.0 / (fem.dim - 1))
    # an interface face has free SPH particles right outside it: half a face size along
    # its outward normal lies within one face size of one (a side face of the mesh next
    # to the interface corner does not)
    probe = cent + 0.5 * size[:, None] * area / np.linalg.norm(area, axis=1)[:, None]
    near = cKDTree(x_free).query(probe, distance_upper_bound=size.max())[0] <= size
    if not near.any():
        raise InputError(
            "far_field",
            0,
            "no FEM boundary face lies within a kernel "
            "support of the SPH region: the coupling surface does not match",
        )
    faces = faces[near]
    tree = cKDTree(fem.x[faces].mean(axis=1))
    k = min(4, faces.shape[0])
    _, cand = tree.query(x_ghost, k=k)
    cand = np.atleast_2d(cand.reshape(x_ghost.shape[0], -1))
    best_d = np.full(x_ghost.shape[0], np.inf)
    nodes = np.zeros((x_ghost.shape[0], faces.shape[1]), dtype=np.int64)
    w = np.zeros((x_ghost.shape[0], faces.shape[1]))
    for j in range(cand.shape[1]):
        f = faces[cand[:, j]]
        wj, dist = face_projection(fem.x[f], x_ghost)
        better = dist < best_d
        best_d[better], nodes[better], w[better] = dist[better], f[better], wj[better]
    return nodes, w


def face_projection(xf, p):
    """Shape weights of the closest point of each face (nf, k, dim) to p, and distance."""
    if xf.shape[1] == 2:  # 2D edge a → b
        a, b = xf[:, 0], xf[:, 1]
        ab = b - a
        t = np.clip(np.einsum("nd,nd->n", p - a, ab) / np.einsum("nd,nd->n", ab, ab), 0.0, 1.0)
        q = a + t[:, None] * ab
        return np.stack([1.0 - t, t], axis=1), np.linalg.norm(p - q, axis=1)
    # 3D bilinear quad: Gauss–Newton on (s, t) ∈ [−1, 1]², clipped
    st = np.zeros((p.shape[0], 2))
    nat = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    for _ in range(8):
        N = 0.25 * (1 + nat[None, :, 0] * st[:, :1]) * (1 + nat[None, :, 1] * st[:, 1:])
        dNs = 0.25 * nat[None, :, 0] * (1 + nat[None, :, 1] * st[:, 1:])
        dNt = 0.25 * nat[None, :, 1] * (1 + nat[None, :, 0] * st[:, :1])
        q = np.einsum("nk,nkd->nd", N, xf)
        J = np.stack(
            [np.einsum("nk,nkd->nd", dNs, xf), np.einsum("nk,nkd->nd", dNt, xf)], axis=2
        )  # (n, 3, 2)
        r = p - q
        JtJ = np.einsum("ndi,ndj->nij", J, J)
        step = np.linalg.solve(JtJ, np.einsum("ndi,nd->ni", J, r)[..., None])[..., 0]
        st = np.clip(st + step, -1.0, 1.0)
    N = 0.25 * (1 + nat[None, :, 0] * st[:, :1]) * (1 + nat[None, :, 1] * st[:, 1:])
    q = np.einsum("nk,nkd->nd", N, xf)
    return N, np.linalg.norm(p - q, axis=1)


class GhostTie:
    """``GhostTie(sph, fem)``: ties the GHOST particles of ``sph`` to the elements of
    ``fem`` that hold them (see the module docstring)."""

    def __init__(self, sph, fem, stress: str = "nodal"):
        if stress not in ("nodal", "element"):
            raise InputError("coupling.stress", stress, "must be 'nodal' or 'element'")
        self.stress = stress
        self.a, self.b = sph.name, fem.name
        self.sph, self.fem = sph, fem
        st = sph.state
        if st.dim != fem.dim:
            raise InputError(
                "far_field", fem.dim, f"FEM dimension differs from the SPH dimension {st.dim}"
            )
        ghost = (st.flags & GHOST) != 0
        if not ghost.any():
            raise InputError("far_field", 0, "no SPH ghost particles lie in the FEM region")
        self.ids = np.sort(st.id[ghost])
        self._rows_at = -1
        self._refresh_rows()
        elem, xi = fem.locate(st.x[self.rows])
        missing = elem < 0
        if missing.any():
            k = int(np.nonzero(missing)[0][0])
            raise InputError(
                "far_field",
                st.x[self.rows][k].tolist(),
                f"{int(missing.sum())} ghost particles lie outside every "
                "element: the coupling surface of the SPH region does not "
                "match the FEM mesh",
            )
        self.elem = elem
        self.nodes = fem.conn[elem]  # (ng, nen)
        self.w = shape_numpy(xi)  # (ng, nen) shape-function values at the ghosts
        # elements around the ghosts' nodes: their volume-weighted stress average at
        # those nodes, interpolated with N_k, gives each ghost a stress that varies
        # inside its element (second order) instead of the element's one value
        gnodes = np.unique(self.nodes)
        touch = np.isin(fem.conn, gnodes).any(axis=1)
        self._near = np.nonzero(touch)[0]
        self._node_local = np.full(fem.x.shape[0], -1, dtype=np.int64)
        self._node_local[gnodes] = np.arange(gnodes.size)
        self._gnodes = gnodes
        self._face_nodes, self._face_w = interface_weights(fem, st.x[~ghost], st.x[self.rows])
        self.g = np.asarray(sph._g, dtype=np.float64)
        self._as_on = bool(sph.config.artificial_stress)
        self.after_drift(sph.time)
        self.after_update(sph.time)

    # ------------------------------------------------------------------ helpers
    def _refresh_rows(self) -> None:
        """Rows of the ghosts in the SPH state (re-sorted at every neighbour rebuild)."""
        if self._rows_at == self.sph.rebuilds:
            return
        st = self.sph.state
        pos = np.empty(int(st.id.max()) + 1, dtype=np.int64)
        pos[st.id] = np.arange(st.n)
        self.rows = pos[self.ids]
        self._rows_at = self.sph.rebuilds

    def refresh(self) -> None:
        self._rows_at = -1
        self._refresh_rows()

    def _gather(self, nodal: np.ndarray) -> np.ndarray:
        return np.einsum("gk,gkd->gd", self.w, nodal[self.nodes])

    # ------------------------------------------------------------------ phases
    def after_drift(self, t_new: float) -> None:
        self._refresh_rows()
        st, fem, r = self.sph.state, self.fem, self.rows
        st.x[r] = self._gather(fem.x)
        st.v[r] = self._gather(fem.v)
        st.acc[r] = self._gather(fem.acc)

    def after_update(self, t_new: float) -> None:
        self._refresh_rows()  # the SPH update may have re-sorted its particles
        st, fem, r = self.sph.state, self.fem, self.rows
        st.rho[r] = fem.rho[self.elem]
        st.vol[r] = st.mass[r] / st.rho[r]
        st.c[r] = fem.c[self.elem]
        st.damage[r] = fem.damage[self.elem]
        if self.stress == "element":
            S_g, p_g = fem.S[self.elem], fem.p[self.elem]
        else:
            S_g, p_g = self._nodal_stress()
        _ghost_stress(
            r,
            np.arange(r.size),
            S_g,
            p_g,
            self.sph.table.props[:, AS_EPS],
            self._as_on,
            st.mat,
            st.S,
            st.p,
            st.sig,
            st.rstress,
        )

    def _nodal_stress(self):
        """(S, p) at the ghosts from the volume-weighted element averages at the nodes."""
        fem, e = self.fem, self._near
        val = np.concatenate([fem.S[e], fem.p[e, None]], axis=1) * fem.vol[e, None]
        nen = fem.conn.shape[1]
        loc = self._node_local[fem.conn[e]]  # (ne, nen), −1 for nodes without ghosts
        keep = loc >= 0
        acc = np.zeros((self._gnodes.size, 7))
        wsum = np.zeros(self._gnodes.size)
        np.add.at(acc, loc[keep], np.repeat(val, nen, axis=0).reshape(-1, nen, 7)[keep])
        np.add.at(wsum, loc[keep], np.repeat(fem.vol[e], nen).reshape(-1, nen)[keep])
        nodal = acc / wsum[:, None]
        at = np.einsum("gk,gkc->gc", self.w, nodal[self._node_local[self.nodes]])
        return np.ascontiguousarray(at[:, :6]), np.ascontiguousarray(at[:, 6])

    def after_forces(self, t_new: float) -> None:
        self._refresh_rows()
        st, r = self.sph.state, self.rows
        f = st.mass[r, None] * (st.acc[r] - self.g)  # force of the free particles on them
        nodal = np.zeros_like(self.fem.x)
        d = nodal.shape[1]
        contrib = self._face_w[:, :, None] * f[:, None, :]
        np.add.at(nodal, self._face_nodes.ravel(), contrib.reshape(-1, d))
        self.fem.apply_external(nodal)

    def reaction(self) -> np.ndarray:
        """Total force (N, per unit thickness in 2D) the SPH region puts on the FEM now."""
        st, r = self.sph.state, self.rows
        return (st.mass[r, None] * (st.acc[r] - self.g)).sum(axis=0)
