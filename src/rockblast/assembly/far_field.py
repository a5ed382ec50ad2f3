"""An FEM far field from a design's ``[far_field]``: mesh, ghost band, outer dashpots (2D).

The SPH case is built as usual over the whole domain; then the layer ``thickness`` thick
along every non-reflecting edge (the back x = x_min, the bottom y = y_min) becomes
one-point quadrilaterals of the same rock, and the particles there are dropped except a
band at least one kernel support deep next to the near field, which become the ghosts
of the tie (simulation/ghosts.py). The interface lies on the lattice's cell faces, so the
ghosts sit inside elements and the near field keeps its particles exactly as built. The
elements are ``element_size`` (default: the particle spacing) along the interface and
grow by ``growth`` per element outwards; the dashpots (Lysmer–Kuhlemeyer) move from the
outermost particle layer to the mesh's outer faces.

With ``coupling = "contact"`` there is no ghost band: every particle of the layer is
dropped, and the near-field particles next to the interface touch the mesh's interface
faces through a penalty contact (simulation/contact.py): the rock presses on the far
field and slides on it with friction, and the two part where the interface goes into
tension, as across an open joint.

Assumptions (labelled): the far-field layer is rock only (no hole, charge or monitor in
it: refused otherwise); it starts unstressed like the particles (the design format has
no in-situ stress); gravity acts on it as on the particles; 2D only for now. With a contact, the
particles that can touch the interface are those within ``CONTACT_SUPPORTS`` kernel
supports of it at the start (its rock moves far less than that in the SPH phase).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rockblast.assembly.particles import ROCK
from rockblast.errors import InputError
from rockblast.fem.mesh import Mesh, boundary_faces, check_mesh, faces_on_planes
from rockblast.simulation.contact import PenaltyContact
from rockblast.simulation.ghosts import GhostTie
from rockblast.sph.state import GHOST, VISCOUS, ParticleState

GHOST_SUPPORTS = 1.25  # ghost band depth in kernel supports 2h (the tie needs ≥ 1)
CONTACT_SUPPORTS = 2.0  # contact candidates: this many kernel supports 2h from the interface


@dataclass
class FarFieldMesh:
    """The far field's mesh, its material (a Material of the case) and where it meets
    the near field (``x_b``: the back interface, ``y_b``: the bottom one; None: none)."""

    mesh: Mesh
    material: object
    x_b: float | None
    y_b: float | None
    dashpot_faces: np.ndarray
    contact: dict | None = None  # None: tied; else faces, ids and the contact's parameters

    def system(self, gravity=()):
        from rockblast.fem.system import FEMConfig, FEMSystem

        fem = FEMSystem(self.mesh, [self.material], FEMConfig(gravity=tuple(gravity)))
        if self.dashpot_faces.size:
            fem.add_dashpots(self.dashpot_faces)
        return fem

    def coupling(self, sph, fem):
        """The coupling of the near field ``sph`` to this far field ``fem``: the ghost tie,
        or the penalty contact on the interface faces (a contact surface that no particle
        touches is refused: the two would never meet)."""
        if self.contact is None:
            return GhostTie(sph, fem)
        c = self.contact
        pc = PenaltyContact(
            sph,
            fem,
            c["faces"],
            friction=c["friction"],
            penalty_scale=c["penalty_scale"],
            damping_ratio=c["damping_ratio"],
            ids=c["ids"],
        )
        raw, face, *_, dx, _ = pc.gaps()  # raw: a not-square cell's overlap included
        if not np.any((face >= 0) & (np.abs(raw) < 0.125 * dx)):
            raise InputError(
                "far_field.coupling",
                "contact",
                "no particle lies on the far field's interface faces",
            )
        return pc


def graded_from(start: float, end: float, h0: float, growth: float) -> np.ndarray:
    """Node coordinates from ``start`` (fine end, cells h0·growth^k) to ``end``; the cells
    are scaled so that they fill |end − start| exactly."""
    length = abs(end - start)
    n, total, sizes = 0, 0.0, []
    while total < length * (1.0 - 1e-9):
        sizes.append(h0 * growth**n)
        total += sizes[-1]
        n += 1
    w = np.asarray(sizes) * (length / total)
    return start + np.sign(end - start) * np.concatenate([[0.0], np.cumsum(w)])


def _lattice_face(x: np.ndarray, dx0: np.ndarray, value: float) -> float:
    """The particles' cell face (lower or upper, along this axis) nearest to ``value``: the
    lattice's cells are adjusted to its cuts, so faces are read off the particles."""
    faces = np.concatenate([x - 0.5 * dx0, x + 0.5 * dx0])
    return float(faces[np.argmin(np.abs(faces - value))])


def split_far_field(design, state: ParticleState, role, materials, monitors, wall):
    """(reduced state, FarFieldMesh, kept mask) for ``design.far_field.method == "fem"``;
    the reduced state's ids are renumbered 0 … n − 1 (see :func:`renumber_ids`)."""
    ff = design.far_field
    if design.dimension != 2:
        raise InputError("far_field.method", ff.method, "an FEM far field is 2D only for now")
    b = design.boundaries
    back, bottom = b.back.kind == "non_reflecting", b.bottom.kind == "non_reflecting"
    if not (back or bottom):
        raise InputError(
            "far_field.method",
            ff.method,
            "an FEM far field lines the "
            "non-reflecting edges (boundaries.back, boundaries.bottom); "
            "there is none",
        )
    x = state.x
    dx = float(np.median(state.dx0))
    half = 0.5 * state.dx0[:, None]
    lo = (x - half).min(axis=0)
    x_b = _lattice_face(x[:, 0], state.dx0, lo[0] + ff.edge_thickness("back")) if back else None
    y_b = _lattice_face(x[:, 1], state.dx0, lo[1] + ff.edge_thickness("bottom")) if bottom else None
    t = [ff.edge_thickness(e) for e, on in (("back", back), ("bottom", bottom)) if on]
    gx = np.maximum(x_b - x[:, 0], 0.0) if back else np.zeros(state.n)
    gy = np.maximum(y_b - x[:, 1], 0.0) if bottom else np.zeros(state.n)
    depth = np.hypot(gx, gy)  # distance into the far field (0: near field)
    far = depth > 0.0
    if np.any(far & (role != ROCK)):
        raise InputError(
            "far_field.thickness",
            t,
            "the far-field layer reaches a hole's charge, stemming or air: make it thinner",
        )
    for name, ms in monitors.items():
        if np.any(far[np.asarray(ms.ids, dtype=np.int64)]):
            raise InputError(
                "far_field.thickness",
                t,
                f"the far-field layer holds monitor {name!r}: make it thinner",
            )
    if wall is not None and np.any(far[np.asarray(wall.particle, dtype=np.int64)]):
        raise InputError("far_field.thickness", t, "the far-field layer reaches a hole")
    tied = ff.coupling == "tie"
    band = GHOST_SUPPORTS * 2.0 * float(state.h.max()) if tied else 0.0
    if (back and x_b - lo[0] < band + dx) or (bottom and y_b - lo[1] < band + dx):
        raise InputError(
            "far_field.thickness",
            t,
            f"thinner than the ghost band and a cell ({band + dx:.3g} m)",
        )
    keep = ~far | (depth < band)
    reduced = _subset(state, keep)
    reduced.id[:] = np.arange(reduced.n)  # dense again: renumber_ids maps the old ones
    reduced.flags[far[keep]] |= GHOST
    reduced.flags[far[keep]] &= ~VISCOUS  # the dashpots move to the mesh
    rock = [m for m in materials if m.name == design.rock.material]
    if len(rock) != 1:
        raise InputError(
            "rock.material",
            design.rock.material,
            "the far field needs the rock's material in the case",
        )
    # the layer's own extent (particles of the hole lattices may stand proud of the bench)
    fhi = (x[far] + half[far]).max(axis=0)
    mesh, faces = _l_mesh(lo, fhi, x_b, y_b, ff.element_size or dx, ff.growth, x, far, state.dx0)
    contact = None if tied else _contact(ff, mesh, reduced, x_b, y_b)
    return reduced, FarFieldMesh(mesh, rock[0], x_b, y_b, faces, contact), keep


def _contact(ff, mesh: Mesh, state: ParticleState, x_b, y_b) -> dict:
    """The contact's faces (the mesh's boundary faces on the interface lines x = x_b and
    y = y_b), its candidate particles (those within CONTACT_SUPPORTS kernel supports of
    the interface) and the design's parameters."""
    planes = [(axis, v) for axis, v in ((0, x_b), (1, y_b)) if v is not None]
    faces = boundary_faces(mesh.conn)[0]
    dist = np.min([np.abs(state.x[:, axis] - v) for axis, v in planes], axis=0)
    reach = CONTACT_SUPPORTS * 2.0 * float(state.h.max())
    return {
        "faces": faces[faces_on_planes(mesh.x, faces, planes)],
        "ids": state.id[dist < reach].copy(),
        "friction": ff.friction,
        "penalty_scale": ff.penalty_scale,
        "damping_ratio": ff.damping_ratio,
    }


def renumber_ids(keep: np.ndarray):
    """The map old id → new id (−1: dropped) of a build whose ids were its rows."""
    new = np.full(keep.size, -1, dtype=np.int64)
    new[keep] = np.arange(int(keep.sum()))
    return new


def _subset(state: ParticleState, keep: np.ndarray) -> ParticleState:
    """The particles ``keep`` (stable ids kept) as a new state."""
    out = ParticleState(state.dim, int(keep.sum()), state.nsv)
    for k in state.array_names():
        getattr(out, k)[...] = getattr(state, k)[keep]
    return out


def _l_mesh(lo, hi, x_b, y_b, h0, growth, x, far, dx0):
    """Quads over the far-field layer: a tensor grid of lines (fine at the interfaces,
    graded outwards, the particle spacing elsewhere), cells kept where the far-field
    rock is, unused nodes dropped. Returns the mesh and its outer (dashpot) faces."""
    dx = float(np.median(dx0))
    xs = [graded_from(x_b, lo[0], h0, growth)[::-1]] if x_b is not None else [[lo[0]]]
    x_start = x_b if x_b is not None else lo[0]
    xs.append(graded_from(x_start, hi[0], dx, 1.0)[1:])
    ys = [graded_from(y_b, lo[1], h0, growth)[::-1]] if y_b is not None else [[lo[1]]]
    y_start = y_b if y_b is not None else lo[1]
    ys.append(graded_from(y_start, hi[1], dx, 1.0)[1:])
    X, Y = np.concatenate(xs), np.concatenate(ys)
    cx, cy = 0.5 * (X[1:] + X[:-1]), 0.5 * (Y[1:] + Y[:-1])
    CX, CY = np.meshgrid(cx, cy, indexing="ij")
    in_far = np.zeros(CX.shape, dtype=bool)
    if x_b is not None:
        in_far |= CX < x_b
    if y_b is not None:
        in_far |= CY < y_b
    # only cells of rock: a far-field particle of the lattice lies in the cell
    from scipy.spatial import cKDTree

    tree = cKDTree(x[far])
    dist, _ = tree.query(np.column_stack([CX.ravel(), CY.ravel()]))
    cell = np.maximum(np.diff(X)[:, None], np.diff(Y)[None, :]).ravel()
    in_far &= (dist <= 0.75 * cell + dx).reshape(CX.shape)
    ni, nj = X.size, Y.size
    nid = np.arange(ni * nj).reshape(ni, nj)
    ii, jj = np.nonzero(in_far)
    conn = np.stack([nid[ii, jj], nid[ii + 1, jj], nid[ii + 1, jj + 1], nid[ii, jj + 1]], axis=1)
    used, inv = np.unique(conn, return_inverse=True)
    conn = inv.reshape(conn.shape).astype(np.int64)
    XX, YY = np.meshgrid(X, Y, indexing="ij")
    nodes = np.column_stack([XX.ravel(), YY.ravel()])[used]
    check_mesh(nodes, conn)
    faces, _ = boundary_faces(conn)
    planes = [(axis, lo[axis]) for axis, v in ((0, x_b), (1, y_b)) if v is not None]
    return Mesh(nodes, conn), faces[faces_on_planes(nodes, faces, planes)]
