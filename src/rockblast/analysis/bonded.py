"""Outcomes of a bonded-particle blast (rockblast.dem.bonded.BondedDEMSystem): bond breaks
over time and the crack map, fragments as bonded clusters and their area distribution
(docs/dem.md, "The double-hole case"; docs/output.md, "Bonded-particle sections").

- A *fragment* is a set of discs joined by intact bonds (connected components of the bond
  graph, as PFC's fragment logic counts them); its area is the discs' solid area Σπr²
  (ASSUMED: the pores between them not counted, so a fragment's area is (1 − n) of its
  outline's). A disc with no intact bond is a fragment of one disc.
- The gradation is by area, as Cui et al. (2023) grade their fragments: the share of the
  rock's area in fragments no larger than A, at log-spaced A; A50 the area below which half
  of the area lies.
- The *contact-force rose*: the contacts' and intact bonds' force magnitudes |F| summed by
  the direction of their line of centres, in ``bins`` sectors of [0°, 180°) (a direction and
  its opposite are one), as PFC's rose diagrams of contact force (Cui et al. 2023 draw them
  per layer): where the section carries its load.
- A *crack* is a broken bond, drawn as PFC draws it: a segment of the bond's width 2R̄ (R̄ =
  λ̄ min(r_i, r_j)) across the line of centres at the contact point, at the discs'
  positions before the blast (ASSUMED: the crack map of the undeformed section).
"""

from __future__ import annotations

import math

import numpy as np


def fragments(n: int, pairs: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(label of each disc (n,), area of each fragment by label) of the bond graph on ``n``
    discs with intact bonds ``pairs`` (k, 2)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    p = np.asarray(pairs, np.int64).reshape(-1, 2)
    g = coo_matrix((np.ones(len(p)), (p[:, 0], p[:, 1])), shape=(n, n))
    _, labels = connected_components(g, directed=False)
    area = np.bincount(labels, weights=math.pi * np.asarray(r, float) ** 2)
    return labels, area


def gradation(areas, bins: int = 12) -> dict:
    """Area gradation of fragment ``areas`` (m²): ``area_m2`` log-spaced sizes from the
    smallest to the largest fragment and ``passing`` the share of the total area in
    fragments no larger than each; ``a50_m2`` (interpolated in log area)."""
    a = np.sort(np.asarray(areas, float))
    if a.size == 0 or a[-1] <= 0.0:
        return {"area_m2": [], "passing": [], "a50_m2": float("nan")}
    cum = np.cumsum(a) / a.sum()
    grid = np.geomspace(a[0], a[-1], bins) if a[-1] > a[0] else np.array([a[0]])
    passing = cum[np.searchsorted(a, grid, side="right") - 1]
    k = int(np.searchsorted(cum, 0.5))
    a50 = float(a[min(k, a.size - 1)])
    return {"area_m2": grid.tolist(), "passing": passing.tolist(), "a50_m2": a50}


def break_history(times, kinds, t_grid) -> dict:
    """Cumulative counts of bond breaks in ``tension`` and ``shear`` at the times
    ``t_grid`` (s), from each break's time and kind."""
    t = np.asarray(times, float)
    k = np.asarray(kinds, object)
    grid = np.asarray(t_grid, float)
    out = {"time_s": grid.tolist()}
    for kind in ("tension", "shear"):
        tk = np.sort(t[k == kind])
        out[kind] = np.searchsorted(tk, grid, side="right").astype(int).tolist()
    return out


def crack_segments(x0, r, i, j, lam: float = 1.0) -> np.ndarray:
    """(k, 2, 2) end points of the cracks of the broken bonds (i, j) (module docstring)."""
    x0, r = np.asarray(x0, float), np.asarray(r, float)
    i, j = np.asarray(i, np.int64), np.asarray(j, np.int64)
    if i.size == 0:
        return np.zeros((0, 2, 2))
    d = x0[i] - x0[j]
    dist = np.hypot(d[:, 0], d[:, 1])
    n = d / dist[:, None]
    overlap = r[i] + r[j] - dist
    c = x0[j] + n * (r[j] - 0.5 * overlap)[:, None]  # the contact point
    t = np.column_stack([-n[:, 1], n[:, 0]])
    half = lam * np.minimum(r[i], r[j])
    return np.stack([c - half[:, None] * t, c + half[:, None] * t], axis=1)


def force_rose(i, j, force, x, bins: int = 18) -> dict:
    """Σ|F| and the count of the contacts (i, j) with forces ``force`` (k, 2) by the
    direction of x_i − x_j in ``bins`` sectors of [0°, 180°) (module docstring)."""
    i, j = np.asarray(i, np.int64), np.asarray(j, np.int64)
    d = np.asarray(x, float)[i] - np.asarray(x, float)[j]
    ang = np.degrees(np.arctan2(d[:, 1], d[:, 0])) % 180.0
    mag = np.hypot(force[:, 0], force[:, 1])
    k = np.minimum((ang / (180.0 / bins)).astype(int), bins - 1)
    edges = np.arange(bins) * (180.0 / bins)
    return {
        "angle_deg": (edges + 90.0 / bins).tolist(),
        "force_N": np.bincount(k, weights=mag, minlength=bins).tolist(),
        "contacts": np.bincount(k, minlength=bins).astype(int).tolist(),
    }


def section_outcomes(system, x0, holes, t_grid) -> tuple[dict, dict]:
    """Summary entries and tables of a blasted section: ``system`` the bonded DEM at the
    end, ``x0`` the discs' centres before the blast, ``holes`` its hole loads (their
    ``first`` loading times), ``t_grid`` the times of the break history. Returns
    (summary dict, tables: ``cracks`` rows and ``fragments`` areas for the run folder)."""
    b = system.breaks
    kinds = np.asarray(b["kind"], object)
    times = np.asarray(b["time"], float)
    s = system.state
    labels, area = fragments(s.n, system.bonds.pair, s.r)
    counts = np.bincount(labels)
    order = np.argsort(area)[::-1]
    total = float(area.sum())
    big = int(order[0])
    lam = float(system.bond_params.radius_multiplier)
    seg = crack_segments(x0, s.r, b["i"], b["j"], lam)
    group = s.group
    layer_of_break = (
        np.where(group[np.asarray(b["i"], int)] == group[np.asarray(b["j"], int)],
                 group[np.asarray(b["i"], int)], -1)
        if len(b["i"]) else np.zeros(0, int)
    )  # fmt: skip
    hist = break_history(times, kinds, t_grid)
    first = {
        kind: (float(times[kinds == kind].min()) if np.any(kinds == kind) else None)
        for kind in ("tension", "shear")
    }
    summary = {
        "bonds": {
            "initial": int(system.bonds.n + len(times)),
            "intact": int(system.bonds.n),
            "broken_tension": int(np.sum(kinds == "tension")),
            "broken_shear": int(np.sum(kinds == "shear")),
            "first_break_s": first,
            "broken_by_layer": [
                int(np.sum(layer_of_break == g)) for g in range(int(group.max()) + 1)
            ],
            "broken_across_layers": int(np.sum(layer_of_break == -1)),
            "history": hist,
        },
        "fragments": {
            "count": int(np.sum(counts >= 2)),
            "single_discs": int(np.sum(counts == 1)),
            "largest_area_m2": float(area[big]),
            "largest_share": float(area[big] / total) if total > 0 else 0.0,
            "largest_discs": int(counts[big]),
            "largest_centroid_m": [
                float(v)
                for v in np.average(s.x[labels == big], axis=0, weights=s.r[labels == big] ** 2)
            ],
            "total_area_m2": total,
            "gradation": gradation(area[counts >= 2]),
        },
        "contact_rose": _roses(system),
        "holes_first_loading_s": [None if math.isnan(h.first) else float(h.first) for h in holes],
    }
    tables = {
        "cracks": np.column_stack(
            [times, (kinds == "shear").astype(float), seg.reshape(-1, 4)]
        ) if times.size else np.zeros((0, 6)),
        "fragments": np.column_stack([area[order], counts[order]]),
    }  # fmt: skip
    return summary, tables


def _roses(system) -> dict:
    """The rose of the whole section and of each layer (contacts within it) at the end."""
    from rockblast.dem.measure import contact_forces

    i, j, f, _ = contact_forces(system)
    g = system.state.group
    out = {"all": force_rose(i, j, f, system.state.x)}
    for k in range(int(g.max()) + 1):
        own = (g[i] == k) & (g[j] == k)
        out[f"layer{k}"] = force_rose(i[own], j[own], f[own], system.state.x)
    return out


__all__ = [
    "force_rose",
    "break_history",
    "crack_segments",
    "fragments",
    "gradation",
    "section_outcomes",
]
