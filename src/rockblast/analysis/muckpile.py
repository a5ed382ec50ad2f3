"""The muck pile formed, not drawn: all the broken rock settled with the disc DEM.

Every broken-rock fragment (every fragment but the unbroken bench) becomes a disc of its
equivalent area (2D: A = m/ρ per unit thickness, r = √(A/π)) with its own mass. A flown
fragment enters the DEM at its landing time, at its landing point lifted to rest on the
ground, with its impact velocity; a fragment that did not fly (touching the bench, slow)
starts at its hand-off centroid with its velocity and spin. The bench stays where it is as
fixed discs at its particles (radius s/√π, the particle's own area); fragments below the
ground at hand-off are fixed there too. The ground profile is a wall, and a heading's roof
(and the floor under it) bound the pile. The discs' initial overlaps are removed first
(rockblast.dem.separate), then the DEM runs until the kinetic energy falls below a mean
speed ``v_rest`` or ``t_cap`` after the last landing; the pile is the rest positions.

ASSUMED (labelled in docs/dem.md): rock–rock restitution e = 0.3 and friction μ = 0.6
(rock on rock, e.g. the normal restitution 0.2–0.4 of rockfall on rock, Chau, Wong & Wu
2002, Int. J. Rock Mech. Min. Sci. 39:69–77, and sliding friction angles near 30–35°,
Barton 1973, Eng. Geol. 7:287–332), rolling resistance μ_r = 0.3 standing for the
fragments' angularity (Wensrich & Katterfeld 2012, Powder Technology 217:409–417, relate
μ_r to shape); the normal stiffness is the one that lets the median fragment, landing at
the 90th percentile of the impact speeds, overlap 10 % of its radius (a soft contact:
stiffer gives the same pile more slowly). Flight after the first touchdown is the DEM's,
so the ballistic flight's air drag is not applied to bounces (short and slow).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rockblast.dem import ContactParams, DEMSystem, DiscState, SettleResult, separate, settle
from rockblast.dem import ground as ground_walls
from rockblast.dem import roof as roof_wall

RESTITUTION, FRICTION, ROLLING = 0.3, 0.6, 0.3
OVERLAP = 0.1  # overlap / radius of the median fragment at the reference impact speed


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
    """k_n for which the median disc at the 90th-percentile speed overlaps OVERLAP·r:
    ½ m v² = ½ k δ² (module docstring)."""
    m, r = float(np.median(mass)), float(np.median(radius))
    v = max(float(np.percentile(speed, 90)) if speed.size else 0.0, 2.0)
    return m * v * v / (OVERLAP * r) ** 2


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
    v_rest=0.02,
    t_cap=20.0,
    params: ContactParams | None = None,
) -> Rest:
    """Settle fragments ``movers`` (indices; those in ``flight.index`` enter at their
    landing) against the fixed ``bench_particles`` (particle rows of ``x``) and
    ``fixed_fragments`` (module docstring)."""
    ax = list(axes)
    movers = np.asarray(movers, np.int64)
    vol = fragments.volume[movers]
    r = np.sqrt(vol / np.pi)
    m = fragments.mass[movers]
    p = fragments.centroid[movers][:, ax].astype(float)
    v = fragments.velocity[movers][:, ax].astype(float)
    w = np.asarray(getattr(fragments, "omega", np.zeros(fragments.n)), float)
    w = w[movers] if w.ndim == 1 else np.zeros(movers.size)
    t0 = np.zeros(movers.size)
    land = flight.landing
    if land is not None and flight.index.size:
        pos = {int(k): j for j, k in enumerate(flight.index)}
        for a, k in enumerate(movers):
            j = pos.get(int(k))
            if j is None:
                continue
            gy = float(ground.height(land.x[j])) if ground is not None else land.y[j]
            p[a] = (land.x[j], gy + r[a])
            v[a] = (land.vx[j], land.vy[j])
            w[a], t0[a] = 0.0, float(land.t[j])
    impact = np.hypot(land.vx, land.vy) if land is not None else np.zeros(0)
    fixed_x = [np.zeros((0, 2))]
    fixed_r = [np.zeros(0)]
    if bench_particles is not None and len(bench_particles):
        bp = np.asarray(x, float).reshape(fragments.label.size, -1)[bench_particles][:, ax]
        fixed_x.append(bp)
        fixed_r.append(np.broadcast_to(spacing, (fragments.label.size,))[bench_particles])
        fixed_r[-1] = fixed_r[-1] / np.sqrt(np.pi)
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
        t_start=np.concatenate([t0, np.full(nf, -np.inf)]),
    )
    walls = ground_walls(ground) if ground is not None else None
    if roof is not None and walls is not None:
        lo = float(min(state.x[:, 0].min(), 0.0)) - 10.0
        hi = float(state.x[:, 0].max()) + 1e3
        walls = walls + roof_wall(roof, lo, hi)
    # overlaps removed among the rock that is there from the start (landings come later)
    early = t0 <= 0.0
    sub = DiscState(
        state.x[np.concatenate([early, np.ones(nf, bool)])],
        np.zeros((int(early.sum()) + nf, 2)),
        state.r[np.concatenate([early, np.ones(nf, bool)])],
        state.mass[np.concatenate([early, np.ones(nf, bool)])],
        state.inertia[np.concatenate([early, np.ones(nf, bool)])],
        fixed=state.fixed[np.concatenate([early, np.ones(nf, bool)])],
    )
    separate(sub, walls)
    state.x[np.concatenate([early, np.ones(nf, bool)])] = sub.x
    system = DEMSystem(state, par, walls)
    t_end = float(t0.max(initial=0.0)) + t_cap
    res = settle(system, v_rest=v_rest, t_max=t_end)
    return Rest(movers, state.x[: movers.size].copy(), r, m, vol, p, res, kn, nf)
