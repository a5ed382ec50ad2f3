"""Boundary conditions on mesh faces: non-reflecting dashpots and pressure loads.

Faces are node rows ordered outward (rockblast.fem.mesh). The area vector of a face is
its outward normal times its area (2D: per unit thickness): an edge a → b has
(y_b − y_a, −(x_b − x_a)); a bilinear quad face ½(x₂ − x₀) × (x₃ − x₁). Each of the face's
k nodes takes 1/k of it (the exact lumping for a flat face). Axisymmetric meshes (x = r,
per radian) weight an edge by r: node a of edge (a, b) takes ∫N_a r ds = L(2r_a + r_b)/6.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from rockblast.fem.mesh import face_elements
from rockblast.materials.table import SHEAR


def face_area_vectors(x: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(nf, dim) outward area vectors of the faces at the node positions x."""
    if faces.shape[1] == 2:
        d = x[faces[:, 1]] - x[faces[:, 0]]
        return np.column_stack([d[:, 1], -d[:, 0]])
    return 0.5 * np.cross(x[faces[:, 2]] - x[faces[:, 0]], x[faces[:, 3]] - x[faces[:, 1]])


def node_shares(x: np.ndarray, faces: np.ndarray, axi: bool = False) -> np.ndarray:
    """(nf, k) share of each face's area that goes to each of its nodes (sums to 1 per
    face in plane and 3D; r-weighted per radian, in m, if axi)."""
    k = faces.shape[1]
    if not axi:
        return np.full(faces.shape, 1.0 / k)
    ra, rb = x[faces[:, 0], 0], x[faces[:, 1], 0]
    return np.column_stack([(2 * ra + rb) / 6.0, (ra + 2 * rb) / 6.0])


class Dashpots:
    """Lysmer & Kuhlemeyer (1969) viscous boundary: tractions t_n = −ρ c_p v_n and
    t_s = −ρ c_s v_s per unit area, with ρ, c_p = √(c² + 4G(1−D)/3ρ), c_s = √(G(1−D)/ρ) of
    the element behind each face (updated every step); areas and normals from the
    reference geometry (a far-field boundary moves little). Exact for plane waves at
    normal incidence. ``absorbed`` is the work the dashpots have taken out (J, per unit
    thickness in 2D)."""

    def __init__(self, x0: np.ndarray, conn: np.ndarray, faces: np.ndarray, axi: bool = False):
        faces = np.asarray(faces, dtype=np.int64)
        av = face_area_vectors(x0, faces)
        area = np.linalg.norm(av, axis=1)
        k = faces.shape[1]
        self.node = faces.ravel()
        self.elem = np.repeat(face_elements(conn, faces), k)
        if (self.elem < 0).any():
            raise ValueError("dashpot faces must lie on the mesh boundary")
        self.normal = np.repeat(av / area[:, None], k, axis=0)
        self.area = (area[:, None] * node_shares(x0, faces, axi)).ravel()
        self.absorbed = 0.0

    def forces(self, v, rho, c, damage, mat, props) -> np.ndarray:
        """(n_entries, dim) dashpot forces at the entries' nodes."""
        el = self.elem
        g = props[mat[el], SHEAR] * (1.0 - damage[el])
        r = rho[el]
        cp = np.sqrt(c[el] ** 2 + 4.0 / 3.0 * g / r)
        cs = np.sqrt(g / r)
        vn_scalar = np.einsum("ni,ni->n", v[self.node], self.normal)
        vn = vn_scalar[:, None] * self.normal
        vs = v[self.node] - vn
        return -(self.area * r)[:, None] * (cp[:, None] * vn + cs[:, None] * vs)

    def apply(self, v, rho, c, damage, mat, props, force, dt) -> None:
        f = self.forces(v, rho, c, damage, mat, props)
        np.add.at(force, self.node, f)
        self.absorbed -= dt * float(np.sum(f * v[self.node]))


class FacePressure:
    """Pressure p(t) (Pa, compression positive) on faces, on the current geometry:
    nodal force −p·A/k per face node (A the outward area vector). ``pressure`` is a
    number or a function of time."""

    def __init__(
        self, faces: np.ndarray, pressure: float | Callable[[float], float], axi: bool = False
    ):
        self.faces = np.asarray(faces, dtype=np.int64)
        self.pressure = pressure
        self.axi = axi

    def value(self, t: float) -> float:
        return float(self.pressure(t)) if callable(self.pressure) else float(self.pressure)

    def apply(self, x: np.ndarray, t: float, force: np.ndarray) -> None:
        av = -self.value(t) * face_area_vectors(x, self.faces)
        share = node_shares(x, self.faces, self.axi)
        for j in range(self.faces.shape[1]):
            np.add.at(force, self.faces[:, j], share[:, j, None] * av)
