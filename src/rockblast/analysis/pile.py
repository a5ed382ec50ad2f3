"""Muck pile of the landed fragments: height versus distance, range and slope angle.

Deposition (2D section, x horizontal along the throw): each fragment deposits its solid
area A = m/ρ (m² per unit thickness; in 3D pass volume/section width) times a bulking
(swell) factor, spread uniformly over its equivalent diameter centred on its landing point
(or at the point itself when the width is 0). The pile height over a bin of width Δx is the
deposited area in the bin divided by Δx, measured vertically above the ground profile.
Fragments do not roll or slide after landing — the pile is where they first touched down.
The bulking factor of broken rock (loose volume / solid volume, typically about 1.3–1.6 for
blasted rock) is a user choice; 1 gives the solid pile.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rockblast.errors import InputError


@dataclass(frozen=True)
class PileProfile:
    """Height ``height`` (m) above the ground at bin centres ``x`` (edges ``edges``);
    ``ground`` the ground height at the centres (0 when no profile was given)."""

    x: np.ndarray
    edges: np.ndarray
    height: np.ndarray
    ground: np.ndarray

    @property
    def surface(self) -> np.ndarray:
        """Elevation of the pile surface (ground + height)."""
        return self.ground + self.height

    @property
    def area(self) -> float:
        """Deposited area Σ h Δx (m² per unit thickness)."""
        return float(np.sum(self.height * np.diff(self.edges)))


def _spread(edges, x, area, width):
    """Area in each bin of boxes of ``width`` centred at ``x``: the cumulative deposit
    F(e) = Σ A_i clip((e − a_i)/w_i, 0, 1) is piecewise linear, accumulated from the
    slope changes +A/w at a_i = x − w/2 and −A/w at b_i = x + w/2."""
    box = width > 0
    a, b, dens = x[box] - width[box] / 2, x[box] + width[box] / 2, area[box] / width[box]
    t = np.concatenate([a, b])
    ds = np.concatenate([dens, -dens])
    o = np.argsort(t, kind="stable")
    t, ds = t[o], ds[o]
    s1, s2 = np.concatenate([[0.0], np.cumsum(ds)]), np.concatenate([[0.0], np.cumsum(ds * t)])
    j = np.searchsorted(t, edges, side="right")
    cum = s1[j] * edges - s2[j]
    binned = np.diff(cum)
    pts = np.histogram(x[~box], bins=edges, weights=area[~box])[0]
    return binned + pts


def pile_profile(
    x, area, bin_width, width=None, x_range=None, ground=None, bulking=1.0, thickness=1.0
) -> PileProfile:
    """Pile height versus distance from landing points ``x`` (n,) and solid areas ``area``
    (n,) (m² per unit thickness; or volumes with ``thickness`` the section width), each
    spread over ``width`` (n,) (e.g. the fragments' equivalent diameters; default 0)."""
    x = np.asarray(x, float).ravel()
    area = np.broadcast_to(np.asarray(area, float), x.shape) * bulking / thickness
    w = np.zeros_like(x) if width is None else np.broadcast_to(np.asarray(width, float), x.shape)
    if not bin_width > 0:
        raise InputError("bin_width", bin_width, "must be positive")
    if x_range is None:
        x_range = (float(np.min(x - w / 2)), float(np.max(x + w / 2))) if x.size else (0, 1)
    lo, hi = x_range
    nb = max(1, int(np.ceil((hi - lo) / bin_width - 1e-9)))
    edges = lo + bin_width * np.arange(nb + 1)
    h = _spread(edges, x, area, w) / bin_width
    centres = 0.5 * (edges[:-1] + edges[1:])
    g = np.zeros(nb) if ground is None else ground.height(centres)
    return PileProfile(centres, edges, h, g)


def pile_range(profile: PileProfile, threshold=0.1, reference=0.0, direction=1.0) -> float:
    """Farthest distance from ``reference`` (along ``direction``) where the pile height
    exceeds ``threshold`` (m), with linear interpolation between bin centres; 0 if none."""
    d = direction * (profile.x - reference)
    above = profile.height > threshold
    if not np.any(above):
        return 0.0
    order = np.argsort(d)
    d, h, above = d[order], profile.height[order], above[order]
    k = int(np.flatnonzero(above)[-1])
    if k + 1 >= d.size:
        return float(d[k])
    return float(d[k] + (h[k] - threshold) * (d[k + 1] - d[k]) / (h[k] - h[k + 1]))


@dataclass(frozen=True)
class PileSlope:
    """Least-squares line z = intercept + slope·x over the pile's front face between
    ``x_from`` and ``x_to``; ``angle_deg`` = atan |slope| from the horizontal."""

    angle_deg: float
    slope: float
    intercept: float
    x_from: float
    x_to: float
    r2: float
    n_points: int


def pile_slope(profile: PileProfile, lower=0.1, upper=0.9, direction=1.0) -> PileSlope:
    """Slope angle of the pile's front face: the bins beyond the highest point in the throw
    ``direction``, up to where the height first drops below ``lower``·h_max, that lie at or
    below ``upper``·h_max; a least-squares line through their surface elevations. (Bounds
    at 10 % and 90 % keep the rounded crest and the thin toe out of the fit.)"""
    h = profile.height
    if h.size < 3 or not np.max(h) > 0:
        raise InputError("pile", h.size, "needs a pile of at least three bins")
    order = np.argsort(direction * profile.x)
    x, h, z = profile.x[order], h[order], profile.surface[order]
    k = int(np.argmax(h))
    top = h[k]
    tail = np.flatnonzero(h[k:] < lower * top)
    stop = k + (int(tail[0]) if tail.size else h.size - k)
    sel = np.arange(k, stop)
    sel = sel[h[sel] <= upper * top]
    if sel.size < 2:
        raise InputError("pile", sel.size, "front face too short for a slope (refine bins)")
    slope, icpt = np.polyfit(x[sel], z[sel], 1)
    res = z[sel] - (icpt + slope * x[sel])
    tot = np.sum((z[sel] - z[sel].mean()) ** 2)
    return PileSlope(
        float(np.degrees(np.arctan(abs(slope)))),
        float(slope),
        float(icpt),
        float(x[sel].min()),
        float(x[sel].max()),
        float(1 - np.sum(res**2) / tot) if tot > 0 else 1.0,
        int(sel.size),
    )


def mass_percentiles(distance, mass, q=(0.5, 0.9, 0.99)) -> np.ndarray:
    """Distances holding the fractions ``q`` of the mass: the mass-weighted quantiles of
    ``distance``, each fragment's mass counted at its midpoint of the cumulative mass
    (so one stray fragment moves the 99 % point by at most its own mass share)."""
    d = np.asarray(distance, float).ravel()
    m = np.broadcast_to(np.asarray(mass, float), d.shape)
    if d.size == 0 or not m.sum() > 0:
        return np.zeros(len(q))
    o = np.argsort(d, kind="stable")
    d, m = d[o], m[o]
    cum = (np.cumsum(m) - 0.5 * m) / m.sum()
    return np.interp(np.asarray(q, float), cum, d)


@dataclass(frozen=True)
class PileMeasures:
    """Measures of a muck pile that do not hang on one fragment: distances from the
    reference holding 50/90/99 % of the broken mass, the peak of the height profile and
    its distance, the front slope angle, and the farthest single fragment apart."""

    extent: dict
    peak_height: float
    peak_distance: float
    slope_deg: float | None
    farthest: float
    farthest_mass: float

    def summary(self) -> dict:
        return {
            "extent_m": {k: float(v) for k, v in self.extent.items()},
            "peak_height_m": self.peak_height,
            "peak_distance_m": self.peak_distance,
            "front_slope_deg": self.slope_deg,
            "farthest_fragment_m": self.farthest,
            "farthest_fragment_mass_kg": self.farthest_mass,
        }


def pile_measures(x, mass, profile: PileProfile, reference=0.0, direction=1.0) -> PileMeasures:
    """:class:`PileMeasures` of rock at horizontal positions ``x`` (n,) with ``mass`` (n,)
    and its height ``profile``, measured along ``direction`` from ``reference``."""
    d = direction * (np.asarray(x, float).ravel() - reference)
    m = np.broadcast_to(np.asarray(mass, float), d.shape)
    q = (0.5, 0.9, 0.99)
    ext = dict(zip(("p50", "p90", "p99"), mass_percentiles(d, m, q), strict=True))
    k = int(np.argmax(profile.height)) if profile.height.size else 0
    peak = float(profile.height[k]) if profile.height.size else 0.0
    try:
        slope = pile_slope(profile, direction=direction).angle_deg
    except InputError:
        slope = None
    far = int(np.argmax(d)) if d.size else -1
    return PileMeasures(
        ext,
        peak,
        float(direction * (profile.x[k] - reference)) if profile.x.size else 0.0,
        slope,
        float(d[far]) if d.size else 0.0,
        float(m[far]) if d.size else 0.0,
    )
