"""Derived blast-design quantities: burden, charge per metre, stemming ratio, powder factor.

Conventions (SI; x towards the face, y up, origin at the toe):
- The *front* of a hole is the free face, or in a bench with several rows the axis of the
  nearest hole in front of it (the rock between them is its burden).
- Burden along the hole: the shortest distance in the x–y section from a point of the
  charge axis to the front (for points below the floor that is the distance to the toe).
- Burden at the toe: horizontal distance at floor level (y = 0) from the axis to the front.
Rules of thumb quoted in warnings: burden 25–40 hole diameters, stemming ≈ 0.7 burden,
subdrill ≈ 0.3 burden (López Jimeno, López Jimeno & Ayala Carcedo, "Drilling and Blasting
of Rocks", 1995; Konya & Walter, "Surface Blast Design", 1990).
"""

from __future__ import annotations

import math

import numpy as np

from rockblast.design import geometry as geo


def charge_per_metre(density: float, diameter: float) -> float:
    """Linear charge concentration q = ρ_e π d² / 4 (kg/m) of a fully coupled column of
    diameter ``d`` (the charge diameter when decoupled)."""
    return density * math.pi * diameter**2 / 4.0


def charge_mass(density: float, diameter: float, length: float) -> float:
    """Mass of a cylindrical charge column Q = ρ_e π d² L / 4 (kg)."""
    return charge_per_metre(density, diameter) * length


def section_charge_per_thickness(density: float, diameter: float, length: float) -> float:
    """Explosive that a 2D plane-strain section holds per metre of thickness, ρ_e d L (kg/m):
    in plane strain a hole of width d is a slot running through the thickness."""
    return density * diameter * length


def stemming_ratio(stemming: float, burden: float) -> float:
    """Stemming length over burden, T/B (typical ≈ 0.7)."""
    return stemming / burden


def subdrill_ratio(subdrill: float, burden: float) -> float:
    """Subdrill over burden at the toe, J/B (typical ≈ 0.3)."""
    return subdrill / burden


def bench_rock_volume(mean_burden: float, spacing: float, height: float) -> float:
    """Rock broken by one bench hole V = B̄ S H (m³), B̄ the horizontal burden averaged over
    the bench height (the burden itself when face and hole are parallel)."""
    return mean_burden * spacing * height


def powder_factor(mass: float, volume: float) -> float:
    """Specific charge q = Q / V (kg/m³)."""
    return mass / volume


def explosive_density(name: str, library_files=(), override: float | None = None) -> float:
    """Density of an explosive: the design's override, else the material library's."""
    if override is not None:
        return override
    from rockblast.materials import library

    return float(library.material_density(name, tuple(library_files)))


def _front_line(design, i: int) -> np.ndarray:
    """x–y polyline in front of hole ``i``: the nearest hole axis ahead of it, or the face."""
    holes = design.holes
    x0 = [_x_at_floor(h) for h in holes]
    # Only holes drilled downwards form rows (toe holes and lifters are not a front).
    ahead = [
        j
        for j in range(len(holes))
        if x0[j] > x0[i] + holes[i].diameter and holes[j].direction()[1] < -0.5
    ]
    if design.bench.kind == "heading" or not ahead:
        return design.bench.face

    def dz(k: int) -> float:  # in 3D, of the next row take the hole nearest along z
        return abs(holes[k].collar[2] - holes[i].collar[2]) if design.dimension == 3 else 0.0

    j = min(ahead, key=lambda k: (round(x0[k] - x0[i], 6), dz(k)))
    return holes[j].point_at([0.0, holes[j].length])[:, :2]


def _x_at_floor(h) -> float:
    d = h.direction()
    if abs(d[1]) < 1e-12:
        return float(h.collar[0])
    s = h.collar[1] / -d[1]
    return float(h.collar[0] + s * d[0])


def _x_on(line: np.ndarray, y) -> np.ndarray:
    """x of a polyline at heights y (extrapolated linearly beyond a straight segment)."""
    y = np.asarray(y, dtype=float)
    if len(line) == 2:
        (x1, y1), (x2, y2) = line
        if abs(y2 - y1) < 1e-12:  # a horizontal hole ahead: no x at other heights
            return np.full_like(y, np.nan)
        return x1 + (y - y1) * (x2 - x1) / (y2 - y1)
    return geo.face_x_at(line, y)


def burden_profile(design, i: int, n: int = 41) -> dict[str, np.ndarray]:
    """Burden along the charged part of hole ``i`` at ``n`` depths: ``depth`` (along the
    hole), ``elevation`` (y), ``burden`` (shortest distance to the front in the section)
    and ``burden_horizontal`` (x distance at the same elevation)."""
    h = design.holes[i]
    iv = h.explosive_intervals()
    s = np.linspace(min(t for t, _, _ in iv), max(b for _, b, _ in iv), n)
    return burden_at_depths(design, i, s)


def burden_at_depths(design, i: int, depths) -> dict[str, np.ndarray]:
    h = design.holes[i]
    s = np.atleast_1d(np.asarray(depths, dtype=float))
    p = h.point_at(s)[:, :2]
    line = _front_line(design, i)
    return {
        "depth": s,
        "elevation": p[:, 1],
        "burden": geo.polyline_distance(p, line),
        "burden_horizontal": _x_on(line, p[:, 1]) - p[:, 0],
    }


def burden_toe(design, i: int) -> float:
    """Horizontal distance at floor level from the axis of hole ``i`` to its front."""
    return float(_x_on(_front_line(design, i), 0.0) - _x_at_floor(design.holes[i]))


def mean_burden(design, i: int, n: int = 101) -> float:
    """Horizontal burden of hole ``i`` averaged over the bench height (trapezoid rule)."""
    y = np.linspace(0.0, design.bench.height, n)
    h = design.holes[i]
    d = h.direction()
    if abs(d[1]) < 1e-9:  # a horizontal hole has no axis over the bench height
        return burden_toe(design, i)
    x_axis = h.collar[0] + (h.collar[1] - y) / -d[1] * d[0]
    f = _x_on(_front_line(design, i), y) - x_axis
    return float(0.5 * np.sum((f[1:] + f[:-1]) * np.diff(y)) / design.bench.height)


def spacing(design) -> tuple[float, bool]:
    """Hole spacing for the powder factor and whether it was assumed: ``bench.spacing``;
    else in 3D the nearest hole of the same row along z (or the width for a lone hole);
    else 1 m of thickness per 2D hole."""
    if design.bench.spacing is not None:
        return float(design.bench.spacing), False
    if design.dimension == 2:
        return 1.0, True
    holes = design.holes
    x0 = [_x_at_floor(h) for h in holes]
    gaps = [
        abs(a.collar[2] - b.collar[2])
        for k, a in enumerate(holes)
        for m, b in enumerate(holes)
        if m > k and abs(x0[k] - x0[m]) < a.diameter
    ]
    gaps = [g for g in gaps if g > 0.0]
    return (min(gaps), False) if gaps else (float(design.bench.width), True)


def particle_count_estimate(design) -> int:
    """Rock particles at the design's resolution: outline area (× width in 3D) over h^dim,
    with the refinement zone (a strip 2r wide, or a cylinder of radius r in 3D, along each
    charge) at its own spacing. The graded transition is ignored (a rough estimate)."""
    res, dim = design.resolution, design.dimension
    size = abs(geo.polygon_area(design.bench.outline))
    if dim == 3:
        size *= float(design.bench.width)
    zone, h_fine = 0.0, res.spacing
    if res.refinement is not None:
        r, h_fine = res.refinement.radius, res.refinement.spacing
        lengths = [s.length for _, s in design.charge_segments()]
        zone = min(size, sum(2 * r * L if dim == 2 else math.pi * r**2 * L for L in lengths))
    return int(round((size - zone) / res.spacing**dim + zone / h_fine**dim))


def point_burden(design, point) -> float:
    """Burden of a face point: its shortest distance to the nearest borehole axis, collar
    to bottom (stemmed part included).

    ASSUMED reading of Bermejo et al.'s "burden" of a tracked face fragment (the paper
    tabulates it without a formula): the distance from the fragment's place on the face to
    the hole, which is what a face scan and a borehole-deviation survey measure. The same
    definition builds the El Aljibe face (examples/el_aljibe.toml), so the clusters carry
    the measured burdens. In 3D the distance is taken in space.
    """
    p = np.asarray(point, dtype=float).ravel()
    best = np.inf
    for h in design.holes:
        a, b = h.point_at(0.0)[0], h.bottom_point()
        n = min(p.size, a.size)
        best = min(best, float(geo.segment_distance(p[None, :n], a[:n], b[:n])[0]))
    return best
