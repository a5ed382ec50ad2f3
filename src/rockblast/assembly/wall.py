"""Borehole walls for ``loading = "borehole_pressure"``: the faces around an empty charge.

The explosive stretches of a hole are left empty (the cavity). Every particle whose core
cell shares a face with a cavity cell is a wall particle; each shared face is one entry
with the particle id, the unit normal pointing out of the cavity into the particle (the
direction the products push), the face's length (2D, per unit thickness) or area (3D),
the depth along the hole of the face centre and its lighting time. A particle bounding
the cavity on two faces (a thin inert deck between two charges) has two entries. In 3D
the round hole is a staircase of core cells, so the face areas overestimate the wall area
(by at most 4/π); in 2D the slot walls are exact: 2L + d per charge stretch of length L
ending on rock or stemming.

Air decks belong to the cavity: the products fill an air deck within microseconds of
reaching it (that expansion volume is what an air deck is for; e.g. Liu & Katsabanis
1996, "Numerical modelling of the effects of air decking/decoupling in production and
controlled blasting", Rock Fragmentation by Blasting), so their cells count in the cavity
volume and the faces round them are wall faces, lit when the detonation reaches the end of
the charge next to the deck. The deck's air particles stay in place as passive gas; left as
walls, their tiny mass under the products' pressure would take the time step to nothing.
A face whose depth has no lighting time (one lying exactly on a charge's end, or along an
air deck) takes that of the nearest depth inside an explosive stretch: none is left unlit.

The load itself (the products' pressure as the cavity expands along the JWL isentrope,
or a given pressure history) belongs to the SPH package; this module gives it geometry.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rockblast.assembly.holefill import KEY_SHIFT, cavity_mask, core_kind


@dataclass
class BoreholeWall:
    """Wall faces of all holes (one row per face) and the cavities' sizes.

    ``particle`` (row in the state, equal to its id at build), ``normal`` (n, dim),
    ``area`` (m per unit thickness in 2D, m² in 3D), ``depth`` (m), ``t_light`` (s),
    ``hole`` index; per hole: ``cavity_volume`` (m² per unit thickness in 2D: d·L) and
    ``charge_volume`` (the charge's own section, d_c·L) over all its charge stretches, and
    ``share``, the part of the hole inside the domain (½ for a hole on a 3D mirror plane:
    both volumes are that part's; rockblast.assembly.boreholes), and ``section_ratio``,
    the modelled over the real hole section (> 1 for a hole widened to a lattice cell,
    equivalent_cavity; the charge volume stays the real one).
    """

    particle: np.ndarray
    normal: np.ndarray
    area: np.ndarray
    depth: np.ndarray
    t_light: np.ndarray
    hole: np.ndarray
    cavity_volume: np.ndarray
    charge_volume: np.ndarray
    share: np.ndarray | None = None
    section_ratio: np.ndarray | None = None

    def __len__(self) -> int:
        return self.particle.size


def gas_mask(lay, local: np.ndarray) -> np.ndarray:
    """Core cells the products occupy: the explosive stretches and the air decks, over the
    whole hole width (module docstring)."""
    in_hole, seg, _ = core_kind(lay, local, "borehole_pressure")
    air = np.array([s.kind == "air" for s in lay.segments] + [False])
    return cavity_mask(lay, local) | (in_hole & air[seg])


def lit_depth(lay, u) -> np.ndarray:
    """Depths ``u`` moved to the nearest point inside an explosive stretch of the hole (a
    hair inside its ends), where the column's lighting time is defined."""
    u = np.asarray(u, float)
    best, gap = u.copy(), np.full(u.shape, np.inf)
    for s in lay.segments:
        if s.kind != "explosive":
            continue
        eps = 1e-6 * max(s.bottom_depth - s.top_depth, 1e-9)
        c = np.clip(u, s.top_depth + eps, s.bottom_depth - eps)
        closer = np.abs(c - u) < gap
        best[closer], gap[closer] = c[closer], np.abs(c - u)[closer]
    return best


def wall_faces(lay) -> tuple[np.ndarray, ...]:
    """(neighbour flat index, normal (local, unit), face size, face depth u) of every core
    cell face between a cavity cell and a non-cavity cell, plus the cavity volume inside
    the domain and the share of the whole cavity that is."""
    cells = lay.core_cells()
    shape = tuple(len(e) - 1 for e in lay.core_edges)
    cav = gas_mask(lay, cells.centre).reshape(shape)
    size = cells.size.reshape(shape + (len(shape),))
    centre = cells.centre.reshape(shape + (len(shape),))
    flat = np.arange(cav.size).reshape(shape)
    out_idx, out_n, out_a, out_u = [], [], [], []
    pad = np.pad(cav, 1)  # the core keeps rock rows round the hole: no cavity on its edge
    d = len(shape)
    for axis in range(d):
        for step in (1, -1):
            sl = [slice(1, -1)] * d
            sl[axis] = slice(1 + step, pad.shape[axis] - 1 + step)
            ii = np.nonzero(cav & ~pad[tuple(sl)])  # cavity cell i, solid neighbour i + step
            if not ii[0].size:
                continue
            jj = list(ii)
            jj[axis] = ii[axis] + step
            n = np.zeros(d)
            n[axis] = step
            others = [k for k in range(d) if k != axis]
            a = np.prod(size[ii][:, others], axis=1)
            u = centre[ii][:, 0].copy()
            if axis == 0:
                u = u + step * 0.5 * size[ii][:, 0]
            out_idx.append(flat[tuple(jj)])
            out_n.append(np.tile(n, (ii[0].size, 1)))
            out_a.append(a)
            out_u.append(u)
    whole = float(np.sum(cells.volume[cav.ravel()]))
    kept = cav.ravel() & lay.in_domain(lay.frame.to_global(cells.centre))
    vol = float(np.sum(cells.volume[kept]))
    share = vol / whole if whole > 0.0 else 1.0
    if not out_idx:
        dim = len(shape)
        return (np.zeros(0, np.int64), np.zeros((0, dim)), np.zeros(0), np.zeros(0), vol, share)
    return (
        np.concatenate(out_idx),
        np.concatenate(out_n),
        np.concatenate(out_a),
        np.concatenate(out_u),
        vol,
        share,
    )


def build_wall(layouts, keys: np.ndarray, lighting) -> BoreholeWall:
    """Wall faces mapped to particle rows via their core-cell ``keys`` (faces whose cell
    holds no particle, e.g. outside the rock, are dropped). ``lighting(hole, depths)``
    gives the lighting times at the face depths."""
    order = np.argsort(keys)
    sorted_keys = keys[order]
    rows, normals, areas, depths, holes, times = [], [], [], [], [], []
    cav, chg, shares, ratios = [], [], [], []
    for lay in layouts:
        idx, n_loc, a, u, vol, share = wall_faces(lay)
        cav.append(vol)
        shares.append(share)
        ratios.append(lay.section_ratio)
        chg.append(
            share
            * sum(
                s.length * (s.diameter if lay.dim == 2 else np.pi * s.diameter**2 / 4)
                for s in lay.segments
                if s.kind == "explosive"
            )
        )
        k = (np.int64(lay.index) << KEY_SHIFT) + idx
        pos = np.clip(np.searchsorted(sorted_keys, k), 0, max(len(keys) - 1, 0))
        hit = (sorted_keys[pos] == k) if len(keys) else np.zeros(k.size, bool)
        rows.append(order[pos[hit]])
        normals.append(n_loc[hit] @ lay.frame.axes)
        areas.append(a[hit])
        depths.append(u[hit])
        holes.append(np.full(int(hit.sum()), lay.index))
        t = lighting(lay.index, np.clip(u[hit], 0.0, lay.length))
        off = ~np.isfinite(t)  # on a charge's end or along an air deck: nearest charge
        if off.any():
            t[off] = lighting(lay.index, lit_depth(lay, u[hit][off]))
        times.append(t)
    dim = layouts[0].dim if layouts else 2
    cat = lambda p, w=None: np.concatenate(p) if p else np.zeros((0, dim) if w else 0)
    return BoreholeWall(
        cat(rows).astype(np.int64),
        cat(normals, 1).reshape(-1, dim),
        cat(areas),
        cat(depths),
        cat(times),
        cat(holes).astype(np.int64),
        np.array(cav),
        np.array(chg),
        np.array(shares),
        np.array(ratios),
    )
