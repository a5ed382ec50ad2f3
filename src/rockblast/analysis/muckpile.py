"""The muck pile formed, not drawn: all the broken rock settled with the disc DEM.

Every broken-rock fragment (every fragment but the unbroken bench) becomes a disc of its
equivalent area (2D: A = m/ρ per unit thickness, r = √(A/π)) with its own mass, starting at
its hand-off centroid with its velocity and spin. The DEM flies it too, under gravity and
the same quadratic air drag as the ballistic flight (its drag factor k), so fragments meet
each other, the roof and the ground in flight and after it; the ballistic flight still
gives the landing points and the flyrock distance (its integrator is exact to the
tolerance, the DEM's leapfrog to O(dt²)). The bench stays where it is as fixed discs at its
particles (radius s/√π, the particle's own area); fragments below the ground at hand-off
are fixed there too. The ground profile is a wall, and a heading's roof (and the floor
under it) bound the pile. The discs' initial overlaps are removed first
(rockblast.dem.separate), then the DEM runs until the kinetic energy falls below a mean
speed ``v_rest`` or ``t_cap`` after the last landing; the pile is the rest positions.

ASSUMED (labelled in docs/dem.md): rock–rock restitution e = 0.3 and friction μ = 0.6 (rock
on rock, e.g. the normal restitution 0.2–0.4 of rockfall on rock, Chau, Wong & Wu 2002,
Int. J. Rock Mech. Min. Sci. 39:69–77, and sliding friction angles near 30–35°, Barton
1973, Eng. Geol. 7:287–332), rolling resistance μ_r = 0.9 standing for the fragments'
angularity (Wensrich & Katterfeld 2012, Powder Technology 217:409–417, relate μ_r to
shape): a square block resists tipping over its edge with the moment (b/2)·W of its weight
W on half its side, and b/2 = 0.89 R for the disc of the same area, so μ_r = 0.9 makes the
disc resist rolling as the square resists tipping (a disc with μ_r = 0.3 rolled 70 m beyond
the quick Mong Son landings, docs/dem.md); the normal stiffness is the one that lets the
median fragment, landing at half the median impact speed, overlap 20 % of its radius (40 %
at the median speed; a soft contact: stiffer gives the same pile more slowly; at rest the
overlap under its own weight is far smaller). Only the bench particles on its surface
(fewer than 8 bench neighbours within 1.5 spacings, the count inside a square lattice) are
kept as fixed discs; the inside cannot be touched.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rockblast.dem import ContactParams, DEMSystem, DiscState, SettleResult, separate, settle
from rockblast.dem import ground as ground_walls
from rockblast.dem import roof as roof_wall
from rockblast.dem.kernels import find_pairs

RESTITUTION, FRICTION, ROLLING = 0.3, 0.6, 0.9
OVERLAP = 0.2  # overlap / radius of the median fragment at half the median impact speed


@dataclass(frozen=True, eq=False)
class Rest:
    """Rest state of the broken rock: ``index`` (fragments), ``x`` (n, 2) rest centres,
    ``radius``, ``mass``, ``volume``, ``start`` (n, 2) where they entered the DEM;
    ``settle`` the DEM run's :class:`rockblast.dem.SettleResult`; ``kn`` the stiffness."""

    index: np.ndarray
    x: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    volume: np.ndarray
    start: np.ndarray
    settle: SettleResult
    kn: float
    fixed_discs: int

    def summary(self) -> dict:
        s = self.settle
        return {
            "model": "collide",
            "fragments": int(self.index.size),
            "settled": bool(s.settled),
            "settle_time_s": float(s.time),
            "steps": int(s.steps),
            "wall_s": float(s.wall_s),
            "fixed_discs": int(self.fixed_discs),
            "normal_stiffness_N_m": float(self.kn),
        }


def _stiffness(mass, radius, speed) -> float:
    """k_n for which the median disc at half the median impact speed overlaps OVERLAP·r:
    ½ m v² = ½ k δ² (module docstring)."""
    m, r = float(np.median(mass)), float(np.median(radius))
    v = max(0.5 * float(np.median(speed)) if speed.size else 0.0, 2.0)
    return m * v * v / (OVERLAP * r) ** 2


def _surface(x, spacing) -> np.ndarray:
    """Particles with fewer than 8 neighbours within 1.5 spacings (module docstring)."""
    r = 0.75 * spacing
    keys = find_pairs(np.ascontiguousarray(x), r, np.ones(len(r), np.uint8), 2 * r.max() * 1.001)
    count = np.bincount(keys // len(r), minlength=len(r)) + np.bincount(
        keys % len(r), minlength=len(r)
    )
    return count < 8


def form_pile(
    fragments,
    x,
    spacing,
    flight,
    movers,
    fixed_fragments=(),
    bench_particles=None,
    ground=None,
    roof=None,
    axes=(0, 1),
    drag=0.0,
    v_rest=0.02,
    t_cap=20.0,
    params: ContactParams | None = None,
) -> Rest:
    """Fly and settle fragments ``movers`` (indices) from their hand-off state, with air
    drag factors ``drag`` (per mover, 1/m), against the fixed ``bench_particles`` (particle
    rows of ``x``) and ``fixed_fragments``; ``flight`` (the ballistic one) gives the impact
    speeds for the stiffness and the time cap (module docstring)."""
    ax = list(axes)
    movers = np.asarray(movers, np.int64)
    vol = fragments.volume[movers]
    r = np.sqrt(vol / np.pi)
    m = fragments.mass[movers]
    p = fragments.centroid[movers][:, ax].astype(float)
    v = fragments.velocity[movers][:, ax].astype(float)
    w = np.asarray(getattr(fragments, "omega", np.zeros(fragments.n)), float)
    w = w[movers] if w.ndim == 1 else np.zeros(movers.size)
    land = flight.landing
    impact = np.hypot(land.vx, land.vy) if land is not None else np.zeros(0)
    fixed_x = [np.zeros((0, 2))]
    fixed_r = [np.zeros(0)]
    if bench_particles is not None and len(bench_particles):
        bp = np.asarray(x, float).reshape(fragments.label.size, -1)[bench_particles][:, ax]
        sp = np.broadcast_to(np.asarray(spacing, float), (fragments.label.size,))
        sp = sp[bench_particles]
        keep = _surface(bp, sp)
        fixed_x.append(bp[keep])
        fixed_r.append(sp[keep] / np.sqrt(np.pi))
    ff = np.asarray(fixed_fragments, np.int64)
    if ff.size:
        fixed_x.append(fragments.centroid[ff][:, ax])
        fixed_r.append(np.sqrt(fragments.volume[ff] / np.pi))
    fx, fr = np.vstack(fixed_x), np.concatenate(fixed_r)
    nf = fr.size
    kn = _stiffness(m, r, impact) if params is None else params.kn
    par = params or ContactParams(
        kn=kn, restitution=RESTITUTION, friction=FRICTION, rolling=ROLLING
    )
    mf = np.full(nf, float(np.median(m)) if m.size else 1.0)  # any positive: fixed
    state = DiscState(
        np.vstack([p, fx]),
        np.vstack([v, np.zeros((nf, 2))]),
        np.concatenate([r, fr]),
        np.concatenate([m, mf]),
        0.5 * np.concatenate([m, mf]) * np.concatenate([r, fr]) ** 2,
        w=np.concatenate([w, np.zeros(nf)]),
        fixed=np.concatenate([np.zeros(movers.size, bool), np.ones(nf, bool)]),
        drag=np.concatenate([np.broadcast_to(drag, movers.shape), np.zeros(nf)]),
    )
    walls = ground_walls(ground) if ground is not None else None
    if roof is not None and walls is not None:
        lo = float(min(state.x[:, 0].min(), 0.0)) - 10.0
        hi = float(state.x[:, 0].max()) + 1e3
        walls = walls + roof_wall(roof, lo, hi)
    separate(state, walls)  # the equivalent discs of touching fragments overlap
    system = DEMSystem(state, par, walls)
    last = float(np.max(land.t[land.landed], initial=0.0)) if land is not None else 0.0
    res = settle(system, v_rest=v_rest, t_max=last + t_cap)
    return Rest(movers, state.x[: movers.size].copy(), r, m, vol, p, res, kn, nf)
