"""Meshes of 4-node quadrilaterals (2D plane strain) and 8-node hexahedra (3D).

Node order is the usual one of gmsh, VTK and Abaqus: a quad's nodes run counter-clockwise
(natural coordinates (−1,−1), (1,−1), (1,1), (−1,1)); a hex has its ζ = −1 face first
(counter-clockwise seen from +ζ), then the ζ = +1 face. Faces are stored with their
nodes ordered so that the right-hand rule gives the outward normal (2D: the element lies
to the left of the edge a → b).

Generators: :func:`box_quad`, :func:`box_hex` (structured, optionally graded with a
geometric growth ratio), :func:`annulus_quad` (a sector of a ring), :func:`extrude`
(a quad mesh swept along z into hexes). :func:`read_mesh` imports a file through meshio
(gmsh .msh, Abaqus .inp, VTK ...). Every mesh is checked by :func:`check_mesh`: inverted
or degenerate elements raise :class:`rockblast.errors.InputError` naming them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rockblast.errors import InputError

QUAD_FACES = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
HEX_FACES = np.array(
    [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
)
QUAD_NAT = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
HEX_NAT = np.array(
    [
        [-1.0, -1.0, -1.0],
        [1.0, -1.0, -1.0],
        [1.0, 1.0, -1.0],
        [-1.0, 1.0, -1.0],
        [-1.0, -1.0, 1.0],
        [1.0, -1.0, 1.0],
        [1.0, 1.0, 1.0],
        [-1.0, 1.0, 1.0],
    ]
)


@dataclass
class Mesh:
    """Nodes ``x`` (nnode, dim), connectivity ``conn`` (nelem, 4 or 8), material id per
    element ``mat``, named node sets and named boundary face sets (outward-ordered)."""

    x: np.ndarray
    conn: np.ndarray
    mat: np.ndarray | None = None
    node_sets: dict = field(default_factory=dict)
    face_sets: dict = field(default_factory=dict)

    def __post_init__(self):
        self.x = np.ascontiguousarray(self.x, dtype=np.float64)
        self.conn = np.ascontiguousarray(self.conn, dtype=np.int64)
        if self.mat is None:
            self.mat = np.zeros(self.conn.shape[0], dtype=np.int32)
        self.mat = np.ascontiguousarray(self.mat, dtype=np.int32)
        self.node_sets = {k: np.asarray(v, dtype=np.int64) for k, v in self.node_sets.items()}
        self.face_sets = {k: np.asarray(v, dtype=np.int64) for k, v in self.face_sets.items()}
        check_mesh(self.x, self.conn)

    @property
    def dim(self) -> int:
        return self.x.shape[1]

    @property
    def nnode(self) -> int:
        return self.x.shape[0]

    @property
    def nelem(self) -> int:
        return self.conn.shape[0]


def corner_jacobians(x: np.ndarray, conn: np.ndarray) -> np.ndarray:
    """(nelem, nen) Jacobian determinants at the corners (natural-coordinate edge vectors
    from each corner; all positive for a valid, counter-clockwise element)."""
    xe = x[conn]
    if conn.shape[1] == 4:
        out = np.empty(conn.shape)
        for a in range(4):
            e1 = xe[:, (a + 1) % 4] - xe[:, a]
            e2 = xe[:, (a + 3) % 4] - xe[:, a]
            out[:, a] = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        return out
    out = np.empty(conn.shape)
    for a in range(8):
        nb = []
        for k in range(3):
            tgt = HEX_NAT[a].copy()
            tgt[k] = -tgt[k]
            nb.append(int(np.nonzero((HEX_NAT == tgt).all(axis=1))[0][0]))
        ed = [xe[:, b] - xe[:, a] for b in nb]
        s = np.prod(-HEX_NAT[a])  # the three edges point along −sign(ξ_a) in each axis
        out[:, a] = s * np.einsum("ni,ni->n", ed[0], np.cross(ed[1], ed[2]))
    return out


def check_mesh(x, conn) -> None:
    """InputError for an unsupported element, a node index out of range, a repeated node,
    a degenerate (zero-volume) or an inverted element (a non-positive corner Jacobian)."""
    x = np.asarray(x)
    conn = np.asarray(conn)
    if x.ndim != 2 or x.shape[1] not in (2, 3):
        raise InputError("mesh.x", x.shape, "nodes must be an (n, 2) or (n, 3) array")
    nen = {2: 4, 3: 8}[x.shape[1]]
    if conn.ndim != 2 or conn.shape[1] != nen:
        raise InputError("mesh.conn", conn.shape, f"{x.shape[1]}D meshes need {nen}-node elements")
    if conn.size and (conn.min() < 0 or conn.max() >= x.shape[0]):
        raise InputError("mesh.conn", int(conn.max()), "node index out of range")
    if not np.all(np.isfinite(x)):
        raise InputError("mesh.x", "NaN/Inf", "node coordinates must be finite")
    srt = np.sort(conn, axis=1)
    rep = np.nonzero((srt[:, 1:] == srt[:, :-1]).any(axis=1))[0]
    if rep.size:
        raise InputError("mesh.conn", rep[:10].tolist(), "degenerate elements (a node repeated)")
    jac = corner_jacobians(x, conn)
    scale = np.ptp(x, axis=0).max() ** x.shape[1] if x.size else 1.0
    flat = np.nonzero(np.abs(jac).max(axis=1) <= 1e-12 * scale)[0]
    if flat.size:
        raise InputError("mesh.conn", flat[:10].tolist(), "degenerate elements (zero volume)")
    inv = np.nonzero((jac <= 0.0).any(axis=1))[0]
    if inv.size:
        raise InputError(
            "mesh.conn",
            inv[:10].tolist(),
            "inverted elements (non-positive corner Jacobian: nodes in the "
            "wrong order or the element folded)",
        )


def graded(lo: float, hi: float, n: int, ratio: float = 1.0) -> np.ndarray:
    """n + 1 node coordinates from lo to hi, cell k of size h0·ratio^k (geometric growth;
    ratio 1: uniform)."""
    if n < 1:
        raise InputError("mesh.n", n, "need at least one cell per direction")
    if ratio <= 0.0:
        raise InputError("mesh.ratio", ratio, "growth ratio must be positive")
    w = np.ones(n) if ratio == 1.0 else ratio ** np.arange(n)
    return lo + (hi - lo) * np.concatenate([[0.0], np.cumsum(w) / w.sum()])


def _grid_quad(X, Y, names):
    """Quad mesh on a logically rectangular node grid X, Y (ni+1, nj+1); names are the
    set names of the sides i = 0, i = ni, j = 0, j = nj."""
    ni, nj = X.shape[0] - 1, X.shape[1] - 1
    nid = np.arange((ni + 1) * (nj + 1)).reshape(ni + 1, nj + 1)
    conn = np.stack([nid[:-1, :-1], nid[1:, :-1], nid[1:, 1:], nid[:-1, 1:]], axis=-1).reshape(
        -1, 4
    )
    x = np.stack([X.ravel(), Y.ravel()], axis=1)
    sides = {names[0]: nid[0, :], names[1]: nid[-1, :], names[2]: nid[:, 0], names[3]: nid[:, -1]}
    faces = {
        names[0]: np.stack([nid[0, 1:], nid[0, :-1]], axis=1),
        names[1]: np.stack([nid[-1, :-1], nid[-1, 1:]], axis=1),
        names[2]: np.stack([nid[:-1, 0], nid[1:, 0]], axis=1),
        names[3]: np.stack([nid[1:, -1], nid[:-1, -1]], axis=1),
    }
    return Mesh(x, conn, node_sets=sides, face_sets=faces)


def box_quad(lo, hi, n, ratio=(1.0, 1.0)) -> Mesh:
    """Structured quad mesh of the box [lo, hi] with n = (nx, ny) cells; sets xmin, xmax,
    ymin, ymax (nodes and faces)."""
    xs = graded(lo[0], hi[0], int(n[0]), ratio[0])
    ys = graded(lo[1], hi[1], int(n[1]), ratio[1])
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    return _grid_quad(X, Y, ("xmin", "xmax", "ymin", "ymax"))


def annulus_quad(
    r_in: float,
    r_out: float,
    n_r: int,
    n_theta: int,
    theta=(0.0, 0.5 * math.pi),
    ratio: float = 1.0,
) -> Mesh:
    """Quads on the ring sector r_in ≤ r ≤ r_out, θ0 ≤ θ ≤ θ1 (default a quarter);
    radial growth ratio ``ratio``; sets inner, outer, theta0, theta1."""
    if not 0.0 < r_in < r_out:
        raise InputError("mesh.r_in", r_in, "need 0 < r_in < r_out")
    r = graded(r_in, r_out, int(n_r), ratio)
    t = np.linspace(theta[0], theta[1], int(n_theta) + 1)
    R, T = np.meshgrid(r, t, indexing="ij")
    return _grid_quad(R * np.cos(T), R * np.sin(T), ("inner", "outer", "theta0", "theta1"))


def extrude(mesh2d: Mesh, z_lo: float, z_hi: float, nz: int, ratio: float = 1.0) -> Mesh:
    """Hexes from sweeping a quad mesh along z; its node and face sets become side sets,
    plus zmin and zmax."""
    z = graded(z_lo, z_hi, int(nz), ratio)
    n2 = mesh2d.nnode
    x = np.concatenate([np.column_stack([mesh2d.x, np.full(n2, zk)]) for zk in z])
    lay = np.arange(nz)[:, None, None] * n2
    c = mesh2d.conn[None, :, :] + lay
    conn = np.concatenate([c, c + n2], axis=2).reshape(-1, 8)
    mat = np.tile(mesh2d.mat, nz)
    layers = np.arange(nz + 1)[:, None] * n2
    nsets = {k: (v[None, :] + layers).ravel() for k, v in mesh2d.node_sets.items()}
    fsets = {}
    for k, ed in mesh2d.face_sets.items():  # edge (a, b) → face (a, b, b', a')
        f = [
            np.column_stack([ed[:, 0], ed[:, 1], ed[:, 1] + n2, ed[:, 0] + n2]) + i * n2
            for i in range(nz)
        ]
        fsets[k] = np.concatenate(f)
    nsets["zmin"] = np.arange(n2)
    nsets["zmax"] = np.arange(n2) + nz * n2
    fsets["zmin"] = mesh2d.conn[:, ::-1].copy()
    fsets["zmax"] = mesh2d.conn + nz * n2
    return Mesh(x, conn, mat=mat, node_sets=nsets, face_sets=fsets)


def box_hex(lo, hi, n, ratio=(1.0, 1.0, 1.0)) -> Mesh:
    """Structured hex mesh of the box [lo, hi] with n = (nx, ny, nz) cells; sets xmin …
    zmax (nodes and faces)."""
    base = box_quad(lo[:2], hi[:2], n[:2], ratio[:2])
    return extrude(base, lo[2], hi[2], int(n[2]), ratio[2])


def boundary_faces(conn: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(faces (nf, 2|4) outward-ordered, element of each) of the faces used only once."""
    local = QUAD_FACES if conn.shape[1] == 4 else HEX_FACES
    faces = conn[:, local].reshape(-1, local.shape[1])
    elem = np.repeat(np.arange(conn.shape[0]), local.shape[0])
    key = np.sort(faces, axis=1)
    _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    once = cnt[inv.ravel()] == 1
    return faces[once], elem[once]


def faces_on_planes(x: np.ndarray, faces: np.ndarray, planes) -> np.ndarray:
    """Mask of ``faces`` (node lists into ``x``) lying wholly in one of ``planes``,
    (axis, value) pairs (x_axis = value, to 1e-9 of the mesh's extent)."""
    tol = 1e-9 * float(np.ptp(x))
    on = np.zeros(faces.shape[0], dtype=bool)
    for axis, value in planes:
        on |= np.all(np.abs(x[faces, axis] - value) < tol, axis=1)
    return on


def face_elements(conn: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Element owning each boundary face (−1 where a face is not on the boundary)."""
    bf, be = boundary_faces(conn)
    lookup = {tuple(sorted(f)): e for f, e in zip(bf.tolist(), be.tolist(), strict=True)}
    return np.array(
        [lookup.get(tuple(sorted(f)), -1) for f in np.asarray(faces).tolist()], dtype=np.int64
    )


def orient_faces(conn: np.ndarray, faces: np.ndarray, field_name: str) -> np.ndarray:
    """The given faces, re-ordered outward; InputError if one is not a boundary face."""
    bf, _ = boundary_faces(conn)
    lookup = {tuple(sorted(f)): f for f in bf.tolist()}
    out = []
    for f in np.asarray(faces).tolist():
        g = lookup.get(tuple(sorted(f)))
        if g is None:
            raise InputError(field_name, f, "face is not on the mesh boundary")
        out.append(g)
    return np.asarray(out, dtype=np.int64).reshape(-1, np.asarray(faces).shape[1])
