"""Particles of the hole lattices: the core (slot contents and rock around) and the rings.

The borehole is removed from the rock and filled as designed: explosive over the charge
diameter (a decoupled charge leaves the annulus empty), stemming and air decks over the
hole diameter; stretches of the hole the design leaves unfilled stay empty. In 2D plane
strain the hole is a slot of the hole's width (docs/assembly.md). With
``loading = "borehole_pressure"`` the explosive stretches are left empty too and their
walls are tagged (:mod:`rockblast.assembly.wall`).
"""

from __future__ import annotations

import numpy as np

from rockblast.assembly.boreholes import HoleLayout, segment_at
from rockblast.assembly.particles import (
    EXPLOSIVE,
    ROCK,
    ROLE_OF_KIND,
    ParticleSet,
    concat,
    make_set,
)

KEY_SHIFT = 40  # key = hole << 40 | flat core-cell index


def core_kind(lay: HoleLayout, local: np.ndarray, loading: str) -> tuple[np.ndarray, ...]:
    """Per core cell: (in_hole, segment index or −1, filled) where ``filled`` says whether
    a hole cell carries a particle (explosive within the charge diameter in explicit
    loading, stemming and air decks everywhere)."""
    u = local[:, 0]
    t = lay.transverse(local)
    in_hole = (u >= 0.0) & (u <= lay.length) & (t < lay.half_width)
    seg = np.where(in_hole, segment_at(lay, u), -1)
    filled = np.zeros(len(u), dtype=bool)
    for k, s in enumerate(lay.segments):
        on = in_hole & (seg == k)
        if s.kind == "explosive":
            if loading == "explicit":
                filled |= on & (t < 0.5 * s.diameter)
        else:
            filled |= on
    return in_hole, seg, filled


def cavity_mask(lay: HoleLayout, local: np.ndarray) -> np.ndarray:
    """Core cells of the explosive stretches over the whole hole width (the borehole
    cavity that a borehole-pressure load acts in)."""
    in_hole, seg, _ = core_kind(lay, local, "borehole_pressure")
    kinds = np.array([s.kind == "explosive" for s in lay.segments] + [False])
    return in_hole & kinds[seg]


def core_particles(design, lay: HoleLayout, loading: str) -> ParticleSet:
    """Core cells: hole contents (those within the domain's z extent: all but the far half
    of a hole on a 3D mirror) and rock cells whose centre lies in the rock."""
    cells = lay.core_cells()
    x = lay.frame.to_global(cells.centre)
    in_hole, seg, filled = core_kind(lay, cells.centre, loading)
    filled &= lay.in_domain(x)
    shape = tuple(len(e) - 1 for e in lay.core_edges)
    key = (np.int64(lay.index) << KEY_SHIFT) + np.ravel_multi_index(cells.index.T, shape)
    rock = ~in_hole & design.in_rock(x, tol=0.0)
    s0 = lay.spacings[0]
    u = cells.centre[:, 0]
    # a 2D section standing for a row: the stretch above the charge is rock (the row's)
    row = design.dimension == 2 and design.bench.stemming_section == "row"
    parts = [
        make_set(
            x[rock],
            cells.volume[rock],
            s0,
            design.rock_material_at(x[rock]),
            ROCK,
            depth=u[rock],
            band=0,
            owner=lay.index,
            key=key[rock],
        )
    ]
    for k, s in enumerate(lay.segments):
        on = filled & (seg == k)
        if not on.any():
            continue
        role = EXPLOSIVE if s.kind == "explosive" else ROLE_OF_KIND[s.kind]
        mat = s.material
        if row and s.kind == "stemming":
            role, mat = ROCK, design.rock_material_at(x[on])
        parts.append(
            make_set(
                x[on],
                cells.volume[on],
                s0,
                mat,
                role,
                hole=lay.index,
                depth=u[on],
                band=0,
                owner=lay.index,
                key=key[on],
            )
        )
    return concat(parts, lay.dim)


def ring_particles(design, lay: HoleLayout) -> ParticleSet:
    """Rock cells of the graded rings 1..K whose centre lies in the rock."""
    parts = []
    for k in range(1, len(lay.spacings)):
        cells = lay.ring(k)
        x = lay.frame.to_global(cells.centre)
        rock = design.in_rock(x, tol=0.0)
        parts.append(
            make_set(
                x[rock],
                cells.volume[rock],
                lay.spacings[k],
                design.rock_material_at(x[rock]),
                ROCK,
                band=k,
                owner=lay.index,
            )
        )
    return concat(parts, lay.dim)


def owned(ps: ParticleSet, layouts) -> np.ndarray:
    """Ownership where hole lattices overlap: a particle of hole j's band (spacing s) is
    kept unless another hole j' has a finer band there, or an equally fine one and j' < j;
    nothing but the hole's own contents stays inside a borehole."""
    keep = np.ones(len(ps), dtype=bool)
    for lay in layouts:
        other = ps.owner != lay.index
        if not other.any():
            continue
        s_there = lay.spacing_at(ps.x)
        finer = (s_there < ps.spacing) | ((s_there == ps.spacing) & (lay.index < ps.owner))
        keep &= ~(other & finer)
        keep &= ~(lay.in_slot(ps.x) & (ps.hole != lay.index))
    return keep
