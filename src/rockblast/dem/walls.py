"""Rigid walls of the DEM: directed line segments with the free space on their left, and the
convex corners between consecutive segments.

A segment a→b pushes a disc whose centre projects inside it (0 ≤ u < 1: a centre over a
shared vertex belongs to one segment) and lies less than its radius on the free side, s =
n·(p − a) < r, n = (−d_y, d_x)/|d| the left normal of d = b − a (a centre that has crossed
the line, s < 0, is still pushed out, down to s = −r). Where a chain turns right (a convex
corner: a bench crest), a disc beyond both segments' ends touches the corner point instead,
so the corner is felt once, not by both segments; a concave corner (the toe) needs no point,
both segments touch the disc there.

Walls are built from a ground polyline (ballistics.GroundProfile points: x non-decreasing,
free space above, i.e. on the left walking towards +x), a roof (free space below) and
vertical walls (free space towards the middle).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rockblast.errors import InputError


@dataclass(frozen=True, eq=False)
class Walls:
    """``a``, ``b`` (m, 2): segment ends; ``corner`` (c, 2) corner points with the segments
    ``before`` and ``after`` them (c,)."""

    a: np.ndarray
    b: np.ndarray
    corner: np.ndarray
    before: np.ndarray
    after: np.ndarray

    @property
    def n(self) -> int:
        """Number of wall entities (segments, then corners): the contact keys' range."""
        return int(self.a.shape[0] + self.corner.shape[0])

    def __add__(self, other: Walls) -> Walls:
        m = self.a.shape[0]
        return Walls(
            np.vstack([self.a, other.a]),
            np.vstack([self.b, other.b]),
            np.vstack([self.corner, other.corner]),
            np.concatenate([self.before, other.before + m]),
            np.concatenate([self.after, other.after + m]),
        )


def chain(points) -> Walls:
    """Walls along a polyline ``points`` (k, 2), free space on the left of each segment,
    with a corner at each right turn (convex for the free space)."""
    p = np.asarray(points, float).reshape(-1, 2)
    if p.shape[0] < 2 or not np.all(np.isfinite(p)):
        raise InputError("walls", p.tolist(), "a wall chain needs two or more finite points")
    d = np.diff(p, axis=0)
    if np.any(np.hypot(d[:, 0], d[:, 1]) == 0.0):
        raise InputError("walls", p.tolist(), "repeated point (zero-length wall segment)")
    turn = d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0]
    k = np.flatnonzero(turn < 0.0)
    return Walls(
        p[:-1].copy(), p[1:].copy(), p[k + 1].copy(), k.astype(np.int64), (k + 1).astype(np.int64)
    )


def ground(profile) -> Walls:
    """Walls of a ground profile (a ballistics.GroundProfile, or its (k, 2) points)."""
    return chain(getattr(profile, "points", profile))


def roof(height, x_from, x_to) -> Walls:
    """A horizontal roof at ``height`` over x in [x_from, x_to], free space below."""
    lo, hi = sorted((float(x_from), float(x_to)))
    return chain([[hi, height], [lo, height]])


def vertical(x, y_from, y_to, free_side=1.0) -> Walls:
    """A vertical wall at ``x`` from ``y_from`` to ``y_to``, free space towards
    sign(``free_side``) in x (+1: the wall is on the left of the free space)."""
    lo, hi = sorted((float(y_from), float(y_to)))
    pts = [[x, hi], [x, lo]] if free_side > 0 else [[x, lo], [x, hi]]
    return chain(pts)


def empty() -> Walls:
    z2, z = np.zeros((0, 2)), np.zeros(0, np.int64)
    return Walls(z2, z2, z2, z, z)
