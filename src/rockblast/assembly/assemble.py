"""Particles of a whole design: bench lattice, hole cores and graded rings, joined.

Resolution: the base spacing is the design's ``resolution.spacing``; with
``[resolution.refinement]`` every hole gets a core at the refinement spacing reaching
``radius`` from its axis (measured across the hole and beyond both ends), then rings
growing by ``growth`` per band until the base spacing is reached; without refinement the
core is at the base spacing and only MIN_CORE_LAYERS cells wide beyond the wall. The
core is hole-aligned and covers the whole hole (stemming included), a superset of the
"radius around every charge axis" of the design format, so that the stemming is resolved
across the hole as well.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from rockblast.assembly.bench import bench_lattice
from rockblast.assembly.boreholes import band_spacings, layout_hole
from rockblast.assembly.holefill import core_particles, owned, ring_particles
from rockblast.assembly.particles import ROCK, ParticleSet, concat
from rockblast.design import geometry as geo
from rockblast.design.checks import symmetry_planes
from rockblast.errors import InputError

LOADINGS = ("explicit", "borehole_pressure")
MIN_COLUMNS = 2.5  # d/s at least this: the core rounds it to ≥ 3 cells across the hole


@dataclass
class Assembly:
    particles: ParticleSet
    layouts: list
    spacings: list[float]
    base: float
    merged: int = 0
    dropped: int = 0
    warnings: list[str] = field(default_factory=list)


def check_resolution(design, s0: float, field_path: str) -> None:
    """Explicit charges need the hole resolved: d/s0 ≥ 2.5 (three cells across)."""
    for i, h in enumerate(design.holes):
        if h.diameter / s0 < MIN_COLUMNS:
            need = h.diameter / MIN_COLUMNS
            raise InputError(
                field_path,
                s0,
                f"holes[{i}] ({h.name or i}): a {h.diameter * 1e3:g} mm hole needs at least "
                f"3 particles across, i.e. a spacing of at most {need * 1e3:.4g} mm "
                f"(d/{MIN_COLUMNS}) near the charge; refine there, or build with "
                "loading='borehole_pressure' for a coarse model",
            )


def check_apart(design) -> None:
    """Two boreholes must not cut into each other: every axis point of one stays more
    than the sum of the radii from the other's axis (sampled every quarter radius)."""
    holes = design.holes
    for i, a in enumerate(holes):
        for j in range(i + 1, len(holes)):
            b = holes[j]
            gap = 0.5 * (a.diameter + b.diameter)
            n = max(2, int(np.ceil(b.length / (0.25 * min(a.diameter, b.diameter)))) + 1)
            pts = b.point_at(np.linspace(0.0, b.length, n))
            d = geo.segment_distance(pts, a.collar, a.bottom_point())  # any dimension
            if np.min(d) < gap:
                raise InputError(
                    f"holes[{j}].collar",
                    b.collar,
                    f"hole {b.name or j} cuts into hole {a.name or i} (axes "
                    f"{np.min(d) * 1e3:.0f} mm apart, the holes need "
                    f"{gap * 1e3:.0f} mm)",
                )


def close_pairs(ps: ParticleSet) -> np.ndarray:
    """Pairs (k, 2) of particles closer than half the finer of their two spacings."""
    if len(ps) < 2:
        return np.zeros((0, 2), dtype=np.int64)
    pairs = cKDTree(ps.x).query_pairs(0.5 * float(ps.spacing.max()), output_type="ndarray")
    if not len(pairs):
        return pairs.reshape(0, 2)
    d = np.linalg.norm(ps.x[pairs[:, 0]] - ps.x[pairs[:, 1]], axis=1)
    lim = 0.5 * np.minimum(ps.spacing[pairs[:, 0]], ps.spacing[pairs[:, 1]])
    return pairs[d < lim * (1.0 - 1e-9)]


def resolve_close(ps: ParticleSet) -> tuple[ParticleSet, int, int]:
    """Safety net where lattices of different holes overlap: two rock particles closer
    than half the finer spacing merge into one at their centroid (area and mass add up);
    a rock particle that close to a hole's content is dropped. Returns (set, merged,
    dropped). The layouts are built so that this finds nothing in ordinary designs."""
    pairs = close_pairs(ps)
    if not len(pairs):
        return ps, 0, 0
    keep = np.ones(len(ps), dtype=bool)
    used = np.zeros(len(ps), dtype=bool)
    merged = dropped = 0
    for a, b in pairs:
        if used[a] or used[b]:
            continue
        ra, rb = ps.role[a] == ROCK, ps.role[b] == ROCK
        if ra and rb:
            va, vb = ps.vol[a], ps.vol[b]
            ps.x[a] = (va * ps.x[a] + vb * ps.x[b]) / (va + vb)
            ps.vol[a] = va + vb
            ps.spacing[a] = max(ps.spacing[a], ps.spacing[b])
            ps.cell[a] = np.nan
            keep[b] = False
            merged += 1
        elif ra or rb:
            keep[a if ra else b] = False
            dropped += 1
        used[a] = used[b] = True
    return ps.take(keep), merged, dropped


def _slice(design) -> tuple[list[float], tuple[float, float] | None]:
    """z of the 3D domain's mirror planes and its z extent (none in 2D)."""
    if design.dimension != 3:
        return [], None
    return symmetry_planes(design), (0.0, float(design.bench.width))


def build_particles(
    design,
    loading: str = "explicit",
    air_layer: float = 0.0,
    layers: int = 1,
    field_path: str = "resolution.refinement.spacing",
    widen: bool = False,
) -> Assembly:
    """All particles of ``design`` at its current resolution (see the module docstring);
    ``widen``: holes narrower than the core spacing one cell wide (equivalent_cavity)."""
    if loading not in LOADINGS:
        raise InputError("loading", loading, f"must be one of {', '.join(LOADINGS)}")
    res = design.resolution
    base = float(res.spacing)
    ref = res.refinement
    s0 = float(ref.spacing) if ref is not None else base
    radius = float(ref.radius) if ref is not None else 0.0
    spacings = band_spacings(s0, base, ref.growth if ref is not None else None)
    if loading == "explicit":
        check_resolution(
            design, s0, field_path if ref is not None else field_path.replace(".refinement", "")
        )
    check_apart(design)
    mirrors, z_range = _slice(design)
    layouts = [
        layout_hole(i, h, s0, spacings, radius, layers, mirrors, z_range, widen)
        for i, h in enumerate(design.holes)
    ]
    sets = [bench_lattice(design, base, layouts, air_layer)]
    for lay in layouts:
        sets += [core_particles(design, lay, loading), ring_particles(design, lay)]
    ps = concat(sets, design.dimension)
    ps = ps.take(owned(ps, layouts))
    ps, merged, dropped = resolve_close(ps)
    out = Assembly(ps, layouts, spacings, base, merged, dropped)
    if merged or dropped:
        out.warnings.append(
            f"overlapping hole lattices: {merged} rock particle pairs merged, "
            f"{dropped} rock particles dropped next to a hole"
        )
    return out
