"""The particle layout around one borehole: a hole-aligned core lattice and graded rings.

Every hole gets a frame along its axis (u from the collar down the hole, w across it;
3D: w1, w2). Around it sit nested boxes of that frame:

* band 0, the *core*: |w| ≤ r_w and −r_u ≤ u ≤ L + r_u at the finest spacing s0. Its cell
  faces include the hole wall (w = ±d/2), the charge wall of a decoupled charge (±d_c/2)
  and every deck end, so the slot holds exactly what the design puts in it: explosive,
  stemming, air, or nothing where the hole is left empty;
* bands 1..K: rings of ``layers`` cells around the previous box at s_k = s0·gᵏ, while
  s_k is finer than the base spacing (the bench lattice takes over beyond the last ring).

Because each ring's cells tile the ring exactly and sit half a cell inside its faces, two
particles of neighbouring bands are never closer than half the finer spacing, and the
spacing changes by at most the growth factor between neighbours.

A 3D hole whose axis lies in a mirror plane of the domain (a slice's side at z = 0 or
z = width) is half in the slice: its core gets a cell face on the plane (a break at w = 0
along the local axis normal to it), so no particle sits on the plane (its image would
coincide with it) and the cells beyond it, contents included, are left out
(``HoleLayout.z_range``); the wall then holds the half hole's faces and cavity.

With ``equivalent_cavity`` (3D borehole-pressure loading; rockblast.assembly.charges) a hole
narrower than the core spacing s0 is widened to one cell, half-width max(d/2, s0/2): the
hole's stretches (cavity, stemming, decks) are then s0 wide and the rock around them is
cells of the full spacing, not slivers d wide; ``bore_radius`` keeps the real d/2.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rockblast.assembly.lattice import Cells, Frame, hole_frame, in_box, ring_cells, round_half_up
from rockblast.assembly.lattice import tensor_cells as _tensor
from rockblast.design.holes import Segment

# at least this many rock cells of the core lattice on every side of the hole
MIN_CORE_LAYERS = 2


def band_spacings(s0: float, base: float, growth: float | None) -> list[float]:
    """s0, s0·g, s0·g², ... while finer than the base spacing (Refinement: the spacing grows
    by ``growth`` per band until it reaches the base spacing)."""
    out = [float(s0)]
    if growth is None or s0 >= base:
        return out
    s = s0 * growth
    while s < base * (1.0 - 1e-9):
        out.append(float(s))
        s *= growth
    return out


def _core_edges_1d(breaks, spacing: float) -> np.ndarray:
    """Edges over sorted breaks, each interval split into max(1, round(len/s)) cells."""
    b = np.unique(np.asarray(breaks, dtype=float))
    parts = [b[:1]]
    for lo, hi in zip(b[:-1], b[1:], strict=True):
        if hi - lo > 1e-12:
            n = max(1, round_half_up((hi - lo) / spacing))
            parts.append(np.linspace(lo, hi, n + 1)[1:])
    return np.concatenate(parts)


@dataclass
class HoleLayout:
    """Frame, extent and bands of one hole (local coordinates u, w[, w2])."""

    index: int
    name: str
    frame: Frame
    length: float
    half_width: float  # a = d/2
    segments: list[Segment]
    spacings: list[float]
    boxes: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)
    core_edges: list[np.ndarray] = field(default_factory=list)
    layers: int = 1
    z_range: tuple[float, float] | None = None  # 3D: the slice 0 ≤ z ≤ width
    bore_radius: float | None = None  # the real d/2 where the hole was widened

    @property
    def section_ratio(self) -> float:
        """Modelled over real hole section, (2a)²/(π r_b²), for a widened hole (1 when the
        hole is modelled at its own width)."""
        if self.bore_radius is None or self.bore_radius >= self.half_width:
            return 1.0
        return (2.0 * self.half_width) ** 2 / (np.pi * self.bore_radius**2)

    def in_domain(self, points) -> np.ndarray:
        """Global points within the domain's z extent (all of them in 2D)."""
        p = np.atleast_2d(np.asarray(points, float))
        if self.z_range is None or p.shape[1] < 3:
            return np.ones(len(p), dtype=bool)
        lo, hi = self.z_range
        return (p[:, 2] >= lo - 1e-12) & (p[:, 2] <= hi + 1e-12)

    @property
    def dim(self) -> int:
        return self.frame.origin.size

    def transverse(self, local) -> np.ndarray:
        """Distance from the hole axis in the cross-section (|w| in 2D)."""
        return np.sqrt(np.sum(local[:, 1:] ** 2, axis=1))

    def in_slot(self, points) -> np.ndarray:
        """Global points inside the borehole (0 ≤ u ≤ L, distance from the axis < d/2)."""
        loc = self.frame.to_local(points)
        return (
            (loc[:, 0] >= 0.0)
            & (loc[:, 0] <= self.length)
            & (self.transverse(loc) < self.half_width)
        )

    def level(self, points) -> np.ndarray:
        """Band index of the innermost box holding each point (−1: outside every box)."""
        loc = self.frame.to_local(points)
        count = np.zeros(len(loc), dtype=np.int64)
        for lo, hi in self.boxes:
            count += in_box(loc, lo, hi)
        return np.where(count > 0, len(self.boxes) - count, -1)

    def spacing_at(self, points) -> np.ndarray:
        """Band spacing of this hole at each point (inf outside its boxes)."""
        lev = self.level(points)
        s = np.asarray(self.spacings + [np.inf])
        return s[np.where(lev >= 0, lev, len(self.spacings))]

    def core_cells(self) -> Cells:
        return _tensor(self.core_edges)

    def ring(self, k: int) -> Cells:
        lo, hi = self.boxes[k - 1]
        breaks = [[0.0, self.length]] + [[]] * (self.dim - 1)  # collar and bottom planes
        return ring_cells(lo, hi, self.spacings[k], self.layers, breaks)


def mirror_axes(frame: Frame, mirrors, tol: float = 1e-9) -> set[int]:
    """Local transverse axes (1 or 2) normal to a mirror plane z = c that holds the hole's
    axis (3D; ``mirrors`` the planes' z)."""
    if frame.origin.size != 3:
        return set()
    d = frame.axes[0]
    out = set()
    for c in mirrors:
        if abs(d[2]) < tol and abs(frame.origin[2] - c) < tol:
            out |= {k for k in (1, 2) if abs(abs(frame.axes[k][2]) - 1.0) < 1e-9}
    return out


def layout_hole(
    index: int,
    hole,
    s0: float,
    spacings: list[float],
    radius: float,
    layers: int = 1,
    mirrors=(),
    z_range=None,
    widen: bool = False,
) -> HoleLayout:
    """The core lattice and ring boxes of ``hole`` (a design Hole inside its Design).

    The core reaches ``radius`` from the axis (at least MIN_CORE_LAYERS cells of rock
    beyond the wall) and ``radius`` beyond the collar and the bottom along the axis.
    ``mirrors``: z of the domain's mirror planes (3D); ``z_range`` its z extent (module
    docstring: a hole on a mirror); ``widen``: a hole narrower than s0 is made one cell
    wide (equivalent_cavity)."""
    frame = hole_frame(hole.collar, hole.direction())
    L = float(hole.length)
    bore = 0.5 * float(hole.diameter)
    a = max(bore, 0.5 * s0) if widen else bore
    segs = hole.segments()
    m_w = max(MIN_CORE_LAYERS, round_half_up((radius - a) / s0))
    m_u = max(MIN_CORE_LAYERS, round_half_up(radius / s0))
    r_w, r_u = a + m_w * s0, m_u * s0
    u_breaks = [-r_u, 0.0, L, L + r_u]
    for s in segs:
        u_breaks += [s.top_depth, s.bottom_depth]
    u_edges = np.concatenate(
        [
            np.linspace(-r_u, 0.0, m_u + 1)[:-1],
            _core_edges_1d([b for b in u_breaks if 0.0 <= b <= L], s0),
            np.linspace(L, L + r_u, m_u + 1)[1:],
        ]
    )
    w_breaks = [-a, a]
    for s in segs:
        # a decoupled cartridge's own wall (in a widened hole the cavity is the cell)
        if s.kind == "explosive" and s.diameter < 2 * bore - 1e-9 and a == bore:
            w_breaks += [-0.5 * s.diameter, 0.5 * s.diameter]

    def w_edges(split: bool) -> np.ndarray:
        w_in = _core_edges_1d(w_breaks + ([0.0] if split else []), s0)
        return np.concatenate(
            [np.linspace(-r_w, -a, m_w + 1)[:-1], w_in, np.linspace(a, r_w, m_w + 1)[1:]]
        )

    dim = frame.origin.size
    split = mirror_axes(frame, mirrors)
    edges = [u_edges] + [w_edges(k in split) for k in range(1, dim)]
    lo = np.array([e[0] for e in edges])
    hi = np.array([e[-1] for e in edges])
    out = HoleLayout(
        index,
        hole.name or f"hole_{index}",
        frame,
        L,
        a,
        segs,
        list(spacings),
        [(lo, hi)],
        edges,
        layers,
        None if z_range is None else (float(z_range[0]), float(z_range[1])),
        bore if a > bore else None,
    )
    for s in spacings[1:]:
        lo, hi = lo - layers * s, hi + layers * s
        out.boxes.append((lo, hi))
    return out


def segment_at(layout: HoleLayout, u) -> np.ndarray:
    """Index into ``layout.segments`` of the segment holding each depth (−1: none)."""
    u = np.asarray(u, dtype=float)
    out = np.full(u.shape, -1, dtype=np.int64)
    for k, s in enumerate(layout.segments):
        out[(u >= s.top_depth) & (u < s.bottom_depth)] = k
    return out
