"""Flight in 3D over a ground that varies along x only: each path is planar.

Under gravity (along −y) and quadratic drag (along −v) a point mass's acceleration lies
in the vertical plane of its velocity, so it never leaves the vertical plane through its
launch point and its horizontal launch velocity (u_h = (v_x, v_z), direction ê). In that
plane, with s the horizontal distance along ê, the motion is the 2D one with the launch
velocity (|u_h|, v_y), exactly; and where the ground is a bench profile h(x) that does not
change along the row (z), the ground in the plane is h(x₀ + s ê_x). So a 3D flight is a
2D flight per fragment against its own stretched profile, mapped back:
x = x₀ + s ê_x, z = z₀ + s ê_z, v = (v_s ê_x, v_y, v_s ê_z). (The planar reduction of the
point-mass trajectory: e.g. McCoy, *Modern Exterior Ballistics*, 1999, ch. 3, for the
drag-only-along-velocity case; no wind, no lift, no spin.)

ASSUMED: the ground of a 3D blast is the design's (x, y) landing profile extended along z
(a bench or stope whose floor does not change along the row).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from rockblast.ballistics.ground import GroundProfile
from rockblast.ballistics.integrator import states_at
from rockblast.ballistics.trajectory import G, Landing, fly

_ALONG_X = 1e-12  # |ê_x| below this: the path runs along the row, over level ground


@dataclass(frozen=True, eq=False)
class Planar:
    """Each 3D launch as a planar one: ``s0`` = (0, y₀) and ``u`` = (|u_h|, v_y) in the
    path's plane, its horizontal direction ``e`` (n, 2) = (ê_x, ê_z) and origin ``x0``
    (n, 3)."""

    s0: np.ndarray
    u: np.ndarray
    e: np.ndarray
    x0: np.ndarray

    @classmethod
    def of(cls, positions, velocities) -> Planar:
        p = np.atleast_2d(np.asarray(positions, float))
        v = np.atleast_2d(np.asarray(velocities, float))
        uh = np.hypot(v[:, 0], v[:, 2])
        safe = np.where(uh > 0.0, uh, 1.0)
        e = np.where(uh[:, None] > 0.0, np.stack([v[:, 0], v[:, 2]], axis=1) / safe[:, None], 0.0)
        e[uh == 0.0, 0] = 1.0  # straight up: any plane; take x
        s0 = np.stack([np.zeros(len(p)), p[:, 1]], axis=1)
        return cls(s0, np.stack([uh, v[:, 1]], axis=1), e, p.copy())

    def to_3d(self, s, y):
        """Points (n, 3) at plane coordinates (s, y)."""
        s = np.asarray(s, float)
        return np.stack(
            [
                self.x0[:, 0] + s * self.e[:, 0],
                np.asarray(y, float),
                self.x0[:, 2] + s * self.e[:, 1],
            ],
            axis=1,
        )


def ground_in_plane(ground: GroundProfile, x0: float, ex: float) -> GroundProfile:
    """The profile h(x₀ + s ê_x) as a function of s (the path's horizontal distance)."""
    pts = ground.points
    if abs(ex) < _ALONG_X:
        return GroundProfile.flat(float(ground.height(np.array([x0]))[0]))
    inner = pts[1:-1] if ground.extend else pts  # the given vertices, not the extension
    s = (inner[:, 0] - x0) / ex
    q = np.stack([s, inner[:, 1]], axis=1)
    return GroundProfile(q if ex > 0 else q[::-1])


@dataclass(frozen=True, eq=False)
class Landing3D:
    """A 3D landing: the planar ``landing`` (x holding s, the distance along the path) and
    the 3D landing point ``point`` (n, 3) and impact velocity ``velocity`` (n, 3)."""

    landing: Landing
    point: np.ndarray
    velocity: np.ndarray


def fly_3d(positions, velocities, k, ground=None, g=G, **fly_kwargs) -> Landing3D:
    """Fly fragments from ``positions`` (n, 3) with ``velocities`` (n, 3), drag factors
    ``k`` (n,) = ρ_air C_D S/m, to ``ground`` (the x-y profile, level along z)."""
    pl = Planar.of(positions, velocities)
    return fly_planar(pl, pl.s0, pl.u, k, ground, g, **fly_kwargs)


def fly_planar(pl: Planar, start, velocity, k, ground=None, g=G, **fly_kwargs) -> Landing3D:
    """Fly the paths of ``pl`` on from plane states ``start`` (s, y) and ``velocity``
    (v_s, v_y) (e.g. after a roof impact, already in the path's plane)."""
    ground = GroundProfile.flat(0.0) if ground is None else ground
    k = np.broadcast_to(np.asarray(k, float), (pl.x0.shape[0],))
    parts = []
    for i in range(pl.x0.shape[0]):
        gi = ground_in_plane(ground, float(pl.x0[i, 0]), float(pl.e[i, 0]))
        one = slice(i, i + 1)
        parts.append(fly(start[one], velocity[one], k=k[one], ground=gi, g=g, **fly_kwargs))
    land = _stack(parts)
    point = pl.to_3d(land.x, land.y)
    vel = np.stack([land.vx * pl.e[:, 0], land.vy, land.vx * pl.e[:, 1]], axis=1)
    return Landing3D(land, point, vel)


def states_at_3d(positions, velocities, k, times, g=G, max_step=0.005) -> np.ndarray:
    """States (n, T, 6) = (x, y, z, v_x, v_y, v_z) on the drag paths at ``times``."""
    pl = Planar.of(positions, velocities)
    s = states_at(pl.s0, pl.u, k, times, g=g, max_step=max_step)  # (n, T, 4)
    e = pl.e[:, None, :]
    x0 = pl.x0[:, None, :]
    return np.concatenate(
        [
            x0[..., 0:1] + s[..., 0:1] * e[..., 0:1],
            s[..., 1:2],
            x0[..., 2:3] + s[..., 0:1] * e[..., 1:2],
            s[..., 2:3] * e[..., 0:1],
            s[..., 3:4],
            s[..., 2:3] * e[..., 1:2],
        ],
        axis=2,
    )


def _stack(parts) -> Landing:
    if not parts:
        e = np.zeros(0)
        return Landing(e, e, e, e, e, e, e, e, e.astype(np.int64), e.astype(bool))
    return Landing(*(np.concatenate([getattr(p, f.name) for p in parts]) for f in fields(Landing)))
