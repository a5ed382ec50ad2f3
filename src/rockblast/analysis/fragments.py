"""Fragments: particles connected through undamaged neighbours, and their properties.

Bond rule: particles i and j are bonded when both are rock (``mask``), both undamaged,
D_i < D_c and D_j < D_c, and close, |x_i − x_j| < r_c with r_c = factor·(s_i + s_j)/2
(s the particle spacing, scalar or per particle for graded lattices; factor 1.5 takes the
eight nearest neighbours of a square lattice and no farther ones). A fragment is a connected
component of the bond graph (union–find). A particle with D ≥ D_c has no bond and is a
single-particle fragment flagged ``fine``. Works on plain arrays in any dimension 1–3, so
it serves SPH snapshots now and DEM/FEM nodes later. In 2D plane strain, masses are per unit
thickness (kg/m) and m/ρ is an area.

The damage threshold D_c is a user choice (fully damaged RHT material has D = 1); results
should be checked for their sensitivity to it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit, prange
from scipy.spatial import cKDTree

from rockblast.errors import InputError

#: Connection distance in particle spacings (see the module docstring).
FACTOR = 1.5
#: Default damage threshold D_c.
DAMAGE_THRESHOLD = 0.9


def connection_reach(n, spacing, factor=FACTOR) -> np.ndarray:
    """Per-particle reach factor·s (m); a pair is within range when closer than the mean
    reach of its two particles."""
    s = np.broadcast_to(np.asarray(spacing, dtype=float), (n,))
    if np.any(~np.isfinite(s)) or np.any(s <= 0):
        raise InputError("spacing", spacing, "must be positive")
    return factor * s


# --------------------------------------------------------------------------- pairs
def pairs_reference(x, reach, active=None) -> np.ndarray:
    """Pairs (i < j), lexicographically sorted, of active points with
    |x_i − x_j| < (reach_i + reach_j)/2 — k-d tree (scipy) reference."""
    x = np.asarray(x, float).reshape(len(x), -1)
    idx = np.arange(x.shape[0]) if active is None else np.flatnonzero(active)
    if idx.size < 2:
        return np.zeros((0, 2), np.int64)
    p = cKDTree(x[idx]).query_pairs(float(reach[idx].max()), output_type="ndarray")
    p = idx[p]
    d = np.linalg.norm(x[p[:, 0]] - x[p[:, 1]], axis=1)
    p = np.sort(p[d < 0.5 * (reach[p[:, 0]] + reach[p[:, 1]])], axis=1)
    return p[np.lexsort((p[:, 1], p[:, 0]))].astype(np.int64)


@njit(cache=True, parallel=True)
def _scan(xs, rs, cells, keys, starts, ends, dims, out, offsets, fill):
    """Points sorted by cell key; per occupied cell, the three cells of each neighbouring
    row (x offsets −1, 0, 1) hold consecutive keys, so their points are one contiguous block
    found by two binary searches. For each point count (or, when ``fill``, write) the later
    points of those blocks within the mean reach."""
    d = xs.shape[1]
    nz, ny = (3 if d > 2 else 1), (3 if d > 1 else 1)
    for u in prange(keys.size):
        lo = np.empty(nz * ny, np.int64)
        hi = np.empty(nz * ny, np.int64)
        for r in range(nz * ny):
            oy, oz = r % ny - (ny > 1), r // ny - (nz > 1)
            first = cells[u, 0] - 1 + dims[0] * (cells[u, 1] + oy + dims[1] * (cells[u, 2] + oz))
            a = np.searchsorted(keys, first)
            b = np.searchsorted(keys, first + 3)
            lo[r] = starts[a] if a < b else 0
            hi[r] = ends[b - 1] if a < b else 0
        for p in range(starts[u], ends[u]):
            k = offsets[p]
            cnt = 0
            for r in range(nz * ny):
                for q in range(max(lo[r], p + 1), hi[r]):
                    r2 = 0.0
                    for a in range(d):
                        r2 += (xs[p, a] - xs[q, a]) ** 2
                    lim = 0.5 * (rs[p] + rs[q])
                    if r2 < lim * lim:
                        if fill:
                            out[k + cnt, 0] = p
                            out[k + cnt, 1] = q
                        cnt += 1
            if not fill:
                offsets[p] = cnt


def pairs_grid(x, reach, active=None) -> np.ndarray:
    """The pairs of :func:`pairs_reference` (i < j, in a deterministic order of their own)
    from a Numba cell list: cells of the largest reach, hashed by sorted keys so that
    sparse, scattered snapshots stay cheap."""
    x = np.asarray(x, float).reshape(len(x), -1)
    idx = np.arange(x.shape[0]) if active is None else np.flatnonzero(active)
    if idx.size < 2:
        return np.zeros((0, 2), np.int64)
    xa, ra = x[idx], reach[idx]
    size = float(ra.max())
    cells = np.zeros((idx.size, 3), np.int64)
    cells[:, : xa.shape[1]] = np.floor((xa - xa.min(axis=0)) / size).astype(np.int64) + 1
    dims = cells.max(axis=0) + 2
    if float(np.prod(dims.astype(float))) > 2.0**62:
        return pairs_reference(x, reach, active)
    key = cells[:, 0] + dims[0] * (cells[:, 1] + dims[1] * cells[:, 2])
    order = np.argsort(key, kind="stable")
    keys, starts, counts = np.unique(key[order], return_index=True, return_counts=True)
    args = (
        np.ascontiguousarray(xa[order]),
        np.ascontiguousarray(ra[order]),
        np.ascontiguousarray(cells[order][starts]),
        keys,
        starts,
        starts + counts,
        dims,
    )
    cnt = np.zeros(idx.size, np.int64)
    _scan(*args, np.zeros((0, 2), np.int64), cnt, False)
    offsets = np.concatenate([[0], np.cumsum(cnt)[:-1]])
    out = np.empty((int(cnt.sum()), 2), np.int64)
    _scan(*args, out, offsets, True)
    i, j = idx[order[out[:, 0]]], idx[order[out[:, 1]]]
    return np.stack([np.minimum(i, j), np.maximum(i, j)], axis=1)


# --------------------------------------------------------------------------- components
@njit(cache=True)
def _find(parent, a):
    while parent[a] != a:
        parent[a] = parent[parent[a]]  # path halving
        a = parent[a]
    return a


@njit(cache=True)
def _union_find(n, pairs):
    parent = np.arange(n)
    for k in range(pairs.shape[0]):
        a = _find(parent, pairs[k, 0])
        b = _find(parent, pairs[k, 1])
        if a < b:  # the root is always the smallest member
            parent[b] = a
        elif b < a:
            parent[a] = b
    for i in range(n):
        parent[i] = _find(parent, i)
    return parent


def components(n, pairs) -> np.ndarray:
    """Component label of each of n points (0, 1, … in order of each component's smallest
    member) from union–find over ``pairs`` (Numba)."""
    root = _union_find(n, np.ascontiguousarray(pairs, dtype=np.int64))
    return np.unique(root, return_inverse=True)[1].astype(np.int64)


def components_reference(n, pairs) -> np.ndarray:
    """NumPy twin of :func:`components`: minimum-label propagation with pointer jumping."""
    lab = np.arange(n)
    i, j = np.asarray(pairs, np.int64).T if len(pairs) else (np.zeros(0, int),) * 2
    while True:
        new = lab.copy()
        m = np.minimum(lab[i], lab[j])
        np.minimum.at(new, i, m)
        np.minimum.at(new, j, m)
        new = new[new]
        if np.array_equal(new, lab):
            return np.unique(lab, return_inverse=True)[1].astype(np.int64)
        lab = new


# --------------------------------------------------------------------------- fragments
@dataclass(frozen=True, eq=False)
class Fragments:
    """K fragments of a snapshot. Per particle: ``label`` (N,), −1 outside the rock mask;
    ``ids`` the stable particle ids. Per fragment: ``count``, ``mass``, ``volume`` (Σ m/ρ;
    an area per unit thickness in 2D), ``size`` (equivalent diameter), ``centroid`` and
    ``velocity`` (K, dim), ``omega`` (K,) in 2D or (K, 3) in 3D (rad/s), ``fine``."""

    label: np.ndarray
    ids: np.ndarray
    count: np.ndarray
    mass: np.ndarray
    volume: np.ndarray
    size: np.ndarray
    centroid: np.ndarray
    velocity: np.ndarray
    omega: np.ndarray
    fine: np.ndarray
    order: np.ndarray
    offsets: np.ndarray

    @property
    def n(self) -> int:
        return int(self.mass.size)

    @property
    def speed(self) -> np.ndarray:
        return np.linalg.norm(self.velocity, axis=1)

    def rows(self, k) -> np.ndarray:
        """Snapshot rows of the particles of fragment k."""
        return self.order[self.offsets[k] : self.offsets[k + 1]]

    def members(self, k) -> np.ndarray:
        """Stable ids of the particles of fragment k."""
        return self.ids[self.rows(k)]


def equivalent_diameter(volume, dim) -> np.ndarray:
    """Diameter of the circle of equal area (2D: √(4A/π)) or the sphere of equal volume
    (3D: (6V/π)^(1/3)); the length itself in 1D."""
    v = np.asarray(volume, float)
    return {1: v, 2: np.sqrt(4 * v / np.pi), 3: np.cbrt(6 * v / np.pi)}[dim]


def fragment_properties(label, x, v, mass, rho, fine_particle=None, ids=None) -> Fragments:
    """Mass, centroid, mean velocity (momentum/mass), spin and equivalent size of labelled
    particle groups. Spin of point masses about the centroid: 2D ω = L/I with
    L = Σ m (r × u)_z, I = Σ m |r|²; 3D ω = I⁻¹ L with I = Σ m (|r|² 1 − r rᵀ) (pseudo-
    inverse: collinear or single-particle groups get the least-norm ω). r = x − X, u = v − V."""
    x = np.asarray(x, float).reshape(len(label), -1)
    v = np.asarray(v, float).reshape(x.shape)
    n, dim = x.shape
    m = np.broadcast_to(np.asarray(mass, float), (n,))
    sel = label >= 0
    lab, k = label[sel], int(label.max()) + 1 if np.any(sel) else 0
    ms, xs, vs = m[sel], x[sel], v[sel]
    bc = lambda w: np.bincount(lab, weights=w, minlength=k)
    count = np.bincount(lab, minlength=k)
    msum = bc(ms)
    vol = bc(ms / np.broadcast_to(np.asarray(rho, float), (n,))[sel])
    cen = np.stack([bc(ms * xs[:, a]) for a in range(dim)], axis=1) / msum[:, None]
    vel = np.stack([bc(ms * vs[:, a]) for a in range(dim)], axis=1) / msum[:, None]
    r, u = xs - cen[lab], vs - vel[lab]
    if dim == 2:
        inertia = bc(ms * np.sum(r * r, axis=1))
        ang = bc(ms * (r[:, 0] * u[:, 1] - r[:, 1] * u[:, 0]))
        omega = np.where(inertia > 0, ang / np.where(inertia > 0, inertia, 1.0), 0.0)
    elif dim == 3:
        ang = np.stack([bc(ms * c) for c in np.cross(r, u).T], axis=1)
        r2 = np.sum(r * r, axis=1)
        tens = np.empty((k, 3, 3))
        for a in range(3):
            for b in range(3):
                tens[:, a, b] = bc(ms * ((a == b) * r2 - r[:, a] * r[:, b]))
        omega = np.einsum("kab,kb->ka", np.linalg.pinv(tens, rcond=1e-12), ang)
    else:
        omega = np.zeros(k)
    fine = np.zeros(k, bool)
    if fine_particle is not None:
        fine = (count == 1) & (bc(np.asarray(fine_particle, float)[sel]) > 0)
    order = np.flatnonzero(sel)[np.argsort(lab, kind="stable")]
    return Fragments(
        label,
        np.arange(n) if ids is None else np.asarray(ids),
        count,
        msum,
        vol,
        equivalent_diameter(vol, dim),
        cen,
        vel,
        omega,
        fine,
        order,
        np.concatenate([[0], np.cumsum(count)]),
    )


def identify_fragments(
    x,
    v,
    mass,
    rho,
    damage=None,
    spacing=1.0,
    factor=FACTOR,
    damage_threshold=DAMAGE_THRESHOLD,
    mask=None,
    ids=None,
    method="numba",
) -> Fragments:
    """Fragments of one snapshot (bond rule in the module docstring). ``method``: "numba"
    (cell list + union–find) or "reference" (k-d tree + label propagation)."""
    x = np.asarray(x, float)
    x = x.reshape(-1, 1) if x.ndim == 1 else x
    n = x.shape[0]
    rock = np.ones(n, bool) if mask is None else np.asarray(mask, bool)
    dmg = np.zeros(n) if damage is None else np.broadcast_to(np.asarray(damage, float), (n,))
    bonded = rock & (dmg < damage_threshold)
    reach = connection_reach(n, spacing, factor)
    if method == "numba":
        pairs, comp = pairs_grid(x, reach, bonded), components
    elif method == "reference":
        pairs, comp = pairs_reference(x, reach, bonded), components_reference
    else:
        raise InputError("method", method, "use 'numba' or 'reference'")
    rows = np.flatnonzero(rock)
    local = np.full(n, -1, np.int64)
    local[rows] = np.arange(rows.size)
    label = np.full(n, -1, np.int64)
    label[rows] = comp(rows.size, local[pairs]) if rows.size else []
    return fragment_properties(label, x, v, mass, rho, rock & ~bonded, ids)


# --------------------------------------------------------------------------- in situ
#: Particles whose pre-blast position lay within this many spacings of a far edge of the
#: model touch it (2 spacings: the edge's own particle layer and the next).
EDGE_SPACINGS = 2.0
#: A fragment larger than this fraction of the bench height is counted as in-situ rock.
OVERSIZE_FRACTION = 0.5


def in_situ(fragments: Fragments, x0, spacing, edges, oversize=None, width=EDGE_SPACINGS):
    """Which fragments are in-situ (unbroken) rock rather than broken rock (bool, K).

    A fragment is in situ when (1) one of its particles lay, before the blast, within
    ``width``·s of a far edge of the model — an edge where the rock mass goes on beyond the
    model (back, bottom; a heading's roof), so the fragment is still part of the rock mass
    — or (2) its equivalent size exceeds ``oversize`` (m; e.g. OVERSIZE_FRACTION × the
    bench height), which no blasted block reaches. ``x0``: pre-blast positions, rows as
    ``fragments.label``; ``edges``: (axis, side) pairs, side −1 the lowest coordinate of
    the rock particles along that axis, +1 the highest."""
    lab = fragments.label
    x0 = np.asarray(x0, float).reshape(lab.size, -1)
    s = np.broadcast_to(np.asarray(spacing, float), lab.shape)
    rock = lab >= 0
    near = np.zeros(lab.size, bool)
    for axis, side in edges:
        c = x0[rock, axis]
        edge = c.min() if side < 0 else c.max()
        near[rock] |= np.abs(c - edge) <= width * s[rock]
    out = np.bincount(lab[rock], weights=near[rock], minlength=fragments.n) > 0
    if oversize is not None:
        out |= fragments.size > oversize
    return out
