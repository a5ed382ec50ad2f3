"""Hand-off of fragments from the continuum phase to ballistic flight, and what follows:
landing points, throw, flyrock distance, muck pile and hazard distance.

Which fragments fly: every fragment except the unbroken rock mass ("bench": by default
the heaviest fragment), the fragments still touching it, the slow ones (speed below
``min_speed``) and those whose centroid lies below the ground profile. Touching: a rock
particle within the contact distance CONTACT·(s_i + s_j)/2 of a bench particle, whatever
the damage. CONTACT = 2.5 spacings reaches across one layer of damaged particles — a crack
that has formed but not yet opened — while bonds (1.5 spacings) do not; so a fragment
separated from the bench only by such a crack, or a fine lying on it, stays.

A flown fragment starts at its centroid with its mean velocity (momentum/mass) and flies
under gravity and quadratic drag with :func:`rockblast.ballistics.fly` until it first
touches the ground profile. Flight is in the vertical plane of ``axes`` (horizontal,
vertical); in 3D the third component (along the row) is kept: each path is flown in its
own vertical plane over the landing profile extended along the row
(:mod:`rockblast.ballistics.flight3d`), and the flight's section fields (``start``,
``velocity``, ``landing``) hold its x-y part, ``lateral`` the rest.

Under a roof (an underground heading, ``roof`` = its height above the floor) a rising
fragment that reaches the roof level is stopped there (:func:`roof_impact`) and falls on
from it; the ballistic ground model has no ceiling of its own.

Drag body (``shape``): "sphere" (default) — a sphere of the fragment's equivalent diameter
d and mean density ρ_f, m = ρ_f π d³/6, S = π d²/4, so k = 3 ρ_air C_D/(2 ρ_f d); in 2D
this treats the section's fragment as a compact block, which real flyrock is, rather than
a rod as long as the unit thickness. "prism" (2D) — the plane-strain body itself, a prism
of unit thickness: m = ρ_f A, S = d·1 m, k = 4 ρ_air C_D/(π ρ_f d). The fragment's own mass
is carried through unchanged (per unit thickness in 2D).

After the flight, the pile (``pile``): "collide" (default) settles all the broken rock with
the disc DEM from its landing or hand-off state (analysis.muckpile, docs/dem.md); "deposit"
draws the flown fragments' areas at their landing points (analysis.pile). Either way the
pile measures (analysis.pile.pile_measures) are taken from the rock's final positions.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from rockblast.analysis.fragments import Fragments, connection_reach, pairs_grid
from rockblast.analysis.pile import (
    PileMeasures,
    PileProfile,
    PileSlope,
    pile_measures,
    pile_profile,
    pile_range,
    pile_slope,
)
from rockblast.ballistics import GroundProfile, Landing, fly
from rockblast.ballistics.flight3d import Planar, fly_planar, states_at_3d
from rockblast.ballistics.integrator import states_at
from rockblast.ballistics.trajectory import G, drag_factor
from rockblast.errors import InputError

#: Reason codes of :func:`select_for_flight`.
FLOWN, BENCH, TOUCHING, SLOW, BELOW = 0, 1, 2, 3, 4
REASONS = ("flown", "bench", "touching the bench", "slow", "below the ground")
#: Contact distance in particle spacings (module docstring).
CONTACT = 2.5
#: Default factor between the largest flyrock distance and the hazard (clearance) distance.
#: Richards & Moore (2004, "Flyrock control – by chance or design", ISEE) set clearance
#: distances as a predicted throw times a factor of safety; the value (2 here) is the
#: user's choice and site rules govern it.
SAFETY_FACTOR = 2.0
PILE_MODELS = ("collide", "deposit")


def touching(fragments: Fragments, x, bench, spacing, factor=CONTACT) -> np.ndarray:
    """Fragments (K,) with a particle within the contact distance of a particle of the
    ``bench`` fragments (regardless of damage); the bench fragments themselves are False."""
    x = np.asarray(x, float).reshape(fragments.label.size, -1)
    lab = fragments.label
    rock = lab >= 0
    pairs = pairs_grid(x, connection_reach(lab.size, spacing, factor), rock)
    is_bench = np.zeros(fragments.n, bool)
    is_bench[np.asarray(bench, np.int64)] = True
    a, b = lab[pairs[:, 0]], lab[pairs[:, 1]]
    out = np.zeros(fragments.n, bool)
    out[b[is_bench[a] & ~is_bench[b]]] = True
    out[a[is_bench[b] & ~is_bench[a]]] = True
    return out


def select_for_flight(
    fragments: Fragments,
    x,
    spacing,
    ground=None,
    bench=None,
    min_speed=1.0,
    contact=CONTACT,
    axes=(0, 1),
) -> np.ndarray:
    """Reason code per fragment (K,): FLOWN, BENCH, TOUCHING, SLOW or BELOW (see the module
    docstring). ``bench``: fragment indices of the unbroken rock mass (default: heaviest)."""
    if fragments.n == 0:
        return np.zeros(0, np.int64)
    bench = [int(np.argmax(fragments.mass))] if bench is None else list(np.atleast_1d(bench))
    code = np.full(fragments.n, FLOWN, np.int64)
    code[fragments.speed < min_speed] = SLOW
    if ground is not None:
        h, v = fragments.centroid[:, axes[0]], fragments.centroid[:, axes[1]]
        code[v < ground.height(h, top=False) - 1e-9 * (1 + np.abs(v))] = BELOW
    code[touching(fragments, x, bench, spacing, contact)] = TOUCHING
    code[bench] = BENCH
    return code


def drag_body(fragments: Fragments, index, shape="sphere", thickness=1.0):
    """Mass and frontal area for the drag factor of fragments ``index`` (module docstring)."""
    d = fragments.size[index]
    rho = fragments.mass[index] / fragments.volume[index]
    if shape == "sphere":
        return rho * np.pi * d**3 / 6.0, np.pi * d**2 / 4.0
    if shape == "prism":
        return fragments.mass[index] * thickness, d * thickness
    raise InputError("shape", shape, "use 'sphere' or 'prism'")


@dataclass(frozen=True, eq=False)
class Lateral:
    """The along-row part of a 3D flight: launch ``start`` and ``velocity`` (n, 3) in
    (horizontal, vertical, lateral) order, landing ``z`` and impact ``vz`` (n,)."""

    start: np.ndarray
    velocity: np.ndarray
    z: np.ndarray
    vz: np.ndarray


@dataclass(frozen=True, eq=False)
class Flight:
    """Flown fragments (indices ``index`` into the Fragments) with their own ``mass``,
    ``volume``, ``size``, launch ``start`` and ``velocity`` (n, 2) and ``landing`` in the
    section's axes; in 3D ``lateral`` holds the along-row part (None in 2D)."""

    index: np.ndarray
    mass: np.ndarray
    volume: np.ndarray
    size: np.ndarray
    start: np.ndarray
    velocity: np.ndarray
    landing: Landing
    lateral: Lateral | None = None

    @property
    def end(self) -> np.ndarray:
        return np.stack([self.landing.x, self.landing.y], axis=1)

    @property
    def time_of_flight(self) -> np.ndarray:
        return self.landing.t

    @property
    def launch_speed(self) -> np.ndarray:
        v = self.velocity if self.lateral is None else self.lateral.velocity
        return np.linalg.norm(v, axis=1)


def roof_impact(start, velocity, roof, g=G):
    """Where rising fragments first touch a horizontal roof at height ``roof``.

    Drag-free path from ``start`` (n, 2) with ``velocity`` (n, 2): a fragment below the
    roof whose apex y0 + vy²/(2g) reaches it touches it at
    t_r = (vy − √(vy² − 2g(roof − y0)))/g, x_r = x0 + vx t_r (projectile motion, e.g.
    Halliday, Resnick & Walker, Fundamentals of Physics, ch. 4). The impact is taken as
    perfectly plastic normal to the roof and frictionless along it, leaving (vx, 0): any
    rebound or friction would bring it down sooner and shorter, so the reach is an upper
    bound. Drag over the rise is neglected (over the metres below a roof at tens of m/s it
    changes the speed by the factor e^(−kΔs), < 1 % for a 0.1 m block).
    Returns (hit (n,), t_r (n,), position at the roof (n, 2), velocity after (n, 2)).
    """
    p, v = np.asarray(start, float), np.asarray(velocity, float)
    dy = roof - p[:, 1]
    disc = v[:, 1] ** 2 - 2.0 * g * dy
    hit = (dy > 0.0) & (v[:, 1] > 0.0) & (disc >= 0.0)
    t = np.where(hit, (v[:, 1] - np.sqrt(np.maximum(disc, 0.0))) / g, 0.0)
    pos = np.where(
        hit[:, None], np.stack([p[:, 0] + v[:, 0] * t, np.full(len(p), float(roof))], axis=1), p
    )
    vel = np.where(hit[:, None], np.stack([v[:, 0], np.zeros(len(p))], axis=1), v)
    return hit, t, pos, vel


def fly_fragments(
    fragments: Fragments,
    index,
    ground=None,
    cd=0.8,
    air_density=1.2,
    shape="sphere",
    thickness=1.0,
    axes=(0, 1),
    roof=None,
    **fly_kwargs,
) -> Flight:
    """Launch fragments ``index`` from their centroids with their mean velocities (under a
    ``roof`` height, if given: :func:`roof_impact`)."""
    index = np.asarray(index, np.int64)
    ax = list(axes)
    p, v = fragments.centroid[index][:, ax], fragments.velocity[index][:, ax]
    m, s = drag_body(fragments, index, shape, thickness)
    fly_kwargs.setdefault("t_max", 60.0)
    ground = GroundProfile.flat(0.0) if ground is None else ground
    if fragments.centroid.shape[1] == 3 and index.size:
        k = drag_factor(m, s, cd, air_density) if np.any(np.asarray(cd) > 0) else np.zeros(m.size)
        return _fly_3d(fragments, index, ax, ground, k, roof, m, **fly_kwargs)
    hit, t_r, p1, v1 = (
        roof_impact(p, v, roof, fly_kwargs.get("g", G))
        if roof is not None
        else (np.zeros(len(p), bool), np.zeros(len(p)), p, v)
    )
    land = (
        fly(p1, v1, mass=m, area=s, cd=cd, air_density=air_density, ground=ground, **fly_kwargs)
        if index.size
        else None
    )
    if land is not None and hit.any():
        land = replace(
            land,
            t=land.t + t_r,
            x0=p[:, 0].copy(),
            y0=p[:, 1].copy(),
            max_height=np.where(hit, float(roof), land.max_height),
        )
    return Flight(
        index, fragments.mass[index], fragments.volume[index], fragments.size[index], p, v, land
    )


def _fly_3d(fragments, index, ax, ground, k, roof, mass, **fly_kwargs) -> Flight:
    """3D: each fragment in the vertical plane of its horizontal velocity (flight3d), the
    roof (if any) met in that plane; the Flight's section fields are the x-y part."""
    lat = ({0, 1, 2} - set(ax)).pop()
    cols = ax + [lat]
    p3, v3 = fragments.centroid[index][:, cols], fragments.velocity[index][:, cols]
    pl = Planar.of(p3, v3)
    if roof is not None:
        hit, t_r, q1, u1 = roof_impact(pl.s0, pl.u, roof, fly_kwargs.get("g", G))
    else:
        hit, t_r, q1, u1 = np.zeros(len(p3), bool), np.zeros(len(p3)), pl.s0, pl.u
    l3 = fly_planar(pl, q1, u1, k, ground, **fly_kwargs)
    pl_land = l3.landing
    land = Landing(
        x=l3.point[:, 0],
        y=l3.point[:, 1],
        t=pl_land.t + t_r,
        vx=l3.velocity[:, 0],
        vy=l3.velocity[:, 1],
        x0=p3[:, 0].copy(),
        y0=p3[:, 1].copy(),
        max_height=np.where(hit, float(roof) if roof is not None else 0.0, pl_land.max_height),
        segment=pl_land.segment,  # of each path's own stretched profile
        landed=pl_land.landed,
    )
    lateral = Lateral(p3, v3, l3.point[:, 2], l3.velocity[:, 2])
    return Flight(
        index,
        mass,
        fragments.volume[index],
        fragments.size[index],
        p3[:, :2],
        v3[:, :2],
        land,
        lateral,
    )


def initial_centroids(fragments: Fragments, x0, mass) -> np.ndarray:
    """Mass-weighted centroid (K, dim) of each fragment's particles at other positions
    ``x0`` (rows as in the snapshot; e.g. the pre-blast positions of the same particle ids)."""
    x0 = np.asarray(x0, float).reshape(fragments.label.size, -1)
    sel = fragments.label >= 0
    lab = fragments.label[sel]
    m = np.broadcast_to(np.asarray(mass, float), fragments.label.shape)[sel]
    cen = np.stack(
        [
            np.bincount(lab, weights=m * x0[sel, a], minlength=fragments.n)
            for a in range(x0.shape[1])
        ],
        axis=1,
    )
    return cen / np.bincount(lab, weights=m, minlength=fragments.n)[:, None]


def throw(mass, start, end) -> np.ndarray:
    """Displacement of the centre of mass, Σ m x_end/Σ m − Σ m x_start/Σ m (vector)."""
    m = np.asarray(mass, float)
    if m.size == 0 or not m.sum() > 0:
        return np.zeros(np.shape(start)[-1] if np.ndim(start) == 2 else 2)
    return (m @ np.asarray(end, float) - m @ np.asarray(start, float)) / m.sum()


@dataclass(frozen=True)
class Flyrock:
    """Largest horizontal distance of a landing from the reference along the throw
    direction, and the ``top`` fragments responsible (farthest first)."""

    max_distance: float
    max_speed: float
    max_time_of_flight: float
    index: np.ndarray
    distance: np.ndarray
    mass: np.ndarray
    launch_speed: np.ndarray
    ids: tuple = ()


def flyrock(flight: Flight, reference=0.0, direction=1.0, top=5, fragments=None) -> Flyrock:
    """Flyrock distances measured from ``reference`` (e.g. the face toe), landed only; with
    ``fragments`` the stable particle ids of the responsible fragments are listed too."""
    if flight.landing is None or not np.any(flight.landing.landed):
        e = np.zeros(0)
        return Flyrock(0.0, 0.0, 0.0, e.astype(np.int64), e, e, e)
    ok = flight.landing.landed
    dist = direction * (flight.landing.x - reference)
    order = np.flatnonzero(ok)[np.argsort(-dist[ok], kind="stable")][:top]
    k = flight.index[order]
    ids = () if fragments is None else tuple(fragments.members(j) for j in k)
    return Flyrock(
        float(dist[order[0]]),
        float(flight.launch_speed.max()),
        float(np.nanmax(flight.time_of_flight[ok])),
        k,
        dist[order],
        flight.mass[order],
        flight.launch_speed[order],
        ids,
    )


def hazard_distance(max_distance, safety_factor=SAFETY_FACTOR) -> float:
    """Hazard (clearance) distance = safety factor × largest flyrock distance."""
    if not safety_factor >= 1:
        raise InputError("safety_factor", safety_factor, "must be >= 1")
    return float(safety_factor * max_distance)


@dataclass(frozen=True, eq=False)
class HandOff:
    """Everything after the hand-off: ``reason`` per fragment, the ``flight``, ``throw``
    (centre-of-mass displacement vector of the landed rock), ``flyrock``, ``pile`` and its
    ``slope`` and ``pile_range``, ``hazard_distance``; :meth:`summary` gives the run-summary
    entries (``throw_m`` is the horizontal throw along ``direction``)."""

    reason: np.ndarray
    flight: Flight
    throw: np.ndarray
    flyrock: Flyrock
    pile: PileProfile
    slope: PileSlope | None
    pile_range: float
    hazard_distance: float
    safety_factor: float
    direction: float = 1.0
    measures: PileMeasures | None = None
    rest: object | None = None  # analysis.muckpile.Rest for the "collide" pile
    at_time: dict | None = None

    def summary(self) -> dict:
        f, ok = self.flight, self.flight.landing is not None
        out = self._summary(f, ok)
        if self.measures is not None:
            out["pile"].update(self.measures.summary())
        out["pile"]["model"] = "deposit" if self.rest is None else "collide"
        if self.rest is not None:
            out["pile"]["dem"] = self.rest.summary()
        if self.at_time is not None:
            out["flyrock"]["at_time"] = self.at_time
        if f.lateral is not None and ok:
            self._lateral(out["flyrock"])
        return out

    def _lateral(self, fly: dict) -> None:
        """3D: how far along the row the rock landed from where it was launched (the
        farthest fragments' ``lateral_m``, and the largest over the landed rock)."""
        f = self.flight
        side = f.lateral.z - f.lateral.start[:, 2]
        rows = np.searchsorted(f.index, self.flyrock.index)  # f.index is sorted
        for entry, k in zip(fly["farthest"], rows, strict=True):
            entry["lateral_m"] = float(side[k])
        fly["max_lateral_m"] = float(np.abs(side[f.landing.landed]).max(initial=0.0))

    def _summary(self, f, ok) -> dict:
        return {
            "throw_m": float(self.direction * self.throw[0]),
            "flyrock": {
                "max_distance_m": self.flyrock.max_distance,
                "max_speed_m_s": self.flyrock.max_speed,
                "max_time_of_flight_s": self.flyrock.max_time_of_flight,
                "farthest": [
                    {
                        "fragment": int(k),
                        "distance_m": float(d),
                        "mass_kg": float(m),
                        "launch_speed_m_s": float(u),
                        "particles": int(len(i)),
                    }
                    for k, d, m, u, i in zip(
                        self.flyrock.index,
                        self.flyrock.distance,
                        self.flyrock.mass,
                        self.flyrock.launch_speed,
                        self.flyrock.ids or [()] * len(self.flyrock.index),
                        strict=True,
                    )
                ],
                "hazard_distance_m": self.hazard_distance,
                "safety_factor": self.safety_factor,
            },
            "pile": {
                "range_m": self.pile_range,
                "slope_deg": None if self.slope is None else self.slope.angle_deg,
                "max_height_m": float(self.pile.height.max(initial=0.0)),
            },
            "fragments": {
                "flown": int(f.index.size),
                "landed": int(np.count_nonzero(f.landing.landed)) if ok else 0,
                "mass_flown": float(f.mass.sum()),
            },
        }


def flyrock_at_time(flight: Flight, t, k, reference=0.0, direction=1.0, g=G) -> dict:
    """Where the flown rock is ``t`` s after the hand-off: each fragment on its drag path
    (:func:`rockblast.ballistics.integrator.states_at`, drag factors ``k``) or, once it has
    landed, at its landing point at rest. Reports the fastest rock (largest launch speed):
    distance from ``reference`` along ``direction``, height and speed, and the farthest
    distance of any flown rock at that time. (A heading's roof is not applied here.)"""
    n = flight.index.size
    if n == 0 or flight.landing is None or not t > 0:
        return {"time_after_handoff_s": float(t), "fastest": None, "max_distance_m": 0.0}
    if flight.lateral is None:
        s = states_at(flight.start, flight.velocity, k, [float(t)], g=g)[:, 0]
        pos_air, speed_air = s[:, :2], np.hypot(s[:, 2], s[:, 3])
    else:
        s = states_at_3d(flight.lateral.start, flight.lateral.velocity, k, [float(t)], g=g)[:, 0]
        pos_air, speed_air = s[:, :2], np.linalg.norm(s[:, 3:], axis=1)
    down = flight.landing.landed & (flight.landing.t <= t)
    pos = np.where(down[:, None], flight.end, pos_air)
    speed = np.where(down, 0.0, speed_air)
    d = direction * (pos[:, 0] - reference)
    j = int(np.argmax(flight.launch_speed))
    return {
        "time_after_handoff_s": float(t),
        "fastest": {
            "fragment": int(flight.index[j]),
            "distance_m": float(d[j]),
            "height_m": float(pos[j, 1]),
            "speed_m_s": float(speed[j]),
            "launch_speed_m_s": float(flight.launch_speed[j]),
            "landed": bool(down[j]),
        },
        "max_distance_m": float(d.max()),
        "max_speed_m_s": float(speed.max()),
    }


def hand_off(
    fragments: Fragments,
    x,
    spacing,
    ground=None,
    reference=0.0,
    direction=1.0,
    bench=None,
    min_speed=1.0,
    contact=CONTACT,
    cd=0.8,
    air_density=1.2,
    shape="sphere",
    start=None,
    bin_width=0.5,
    bulking=1.0,
    pile_threshold=0.1,
    safety_factor=SAFETY_FACTOR,
    axes=(0, 1),
    roof=None,
    pile="collide",
    at_time=None,
    dem=None,
    **fly_kwargs,
) -> HandOff:
    """Select, fly and settle (or deposit) the fragments of one snapshot. ``start`` (K, 2):
    the fragments' initial (pre-blast) centroids for the throw, from
    :func:`initial_centroids` (default: the launch centroids). Throw, flyrock distance, pile
    range and slope are measured along ``direction`` (+1: towards +x) from ``reference``
    (e.g. the face toe). ``roof``: height of a roof over the flight (a heading), see
    :func:`roof_impact`. ``pile``: "collide" or "deposit" (module docstring); ``dem``:
    options of :func:`rockblast.analysis.muckpile.form_pile`. ``at_time``: time after the
    hand-off for :func:`flyrock_at_time`."""
    if pile not in PILE_MODELS:
        raise InputError("pile", pile, f"use one of {', '.join(PILE_MODELS)}")
    ground = GroundProfile.flat(0.0) if ground is None else ground
    reason = select_for_flight(fragments, x, spacing, ground, bench, min_speed, contact, axes)
    flight = fly_fragments(
        fragments,
        np.flatnonzero(reason == FLOWN),
        ground,
        cd,
        air_density,
        shape,
        axes=axes,
        roof=roof,
        **fly_kwargs,
    )
    landed = flight.landing.landed if flight.landing is not None else np.zeros(0, bool)
    s0 = flight.start if start is None else np.asarray(start, float)[flight.index][:, list(axes)]
    shift = (
        throw(flight.mass[landed], s0[landed], flight.end[landed]) if landed.any() else np.zeros(2)
    )
    fr = flyrock(flight, reference, direction, fragments=fragments)
    rest = None
    if pile == "collide" and np.any(reason != BENCH):
        from rockblast.analysis.muckpile import form_pile

        bench_rows = np.flatnonzero(np.isin(fragments.label, np.flatnonzero(reason == BENCH)))
        movers = np.flatnonzero((reason != BENCH) & (reason != BELOW))
        m_d, s_d = drag_body(fragments, movers, shape)
        rest = form_pile(
            fragments,
            x,
            spacing,
            flight,
            movers,
            np.flatnonzero(reason == BELOW),
            bench_rows,
            ground,
            roof,
            axes,
            air_density * cd * s_d / m_d,
            **(dem or {}),
        )
        px, pv, pw, pm = rest.x[:, 0], rest.volume, 2 * rest.radius, rest.mass
    elif flight.landing is None:  # nothing flew: an empty pile
        px = pv = pw = pm = np.zeros(0)
    else:
        px, pv = flight.end[landed, 0], flight.volume[landed]
        pw, pm = flight.size[landed], flight.mass[landed]
    prof = (
        pile_profile(px, pv, bin_width, width=pw, ground=ground, bulking=bulking)
        if px.size
        else pile_profile(np.zeros(0), np.zeros(0), bin_width, x_range=(0, 1))
    )
    try:
        slope = pile_slope(prof, direction=direction)
    except InputError:
        slope = None
    k = None
    if at_time is not None and flight.index.size:
        m_d, s_d = drag_body(fragments, flight.index, shape)
        k = air_density * cd * s_d / m_d
    return HandOff(
        reason,
        flight,
        shift,
        fr,
        prof,
        slope,
        pile_range(prof, pile_threshold, reference, direction),
        hazard_distance(fr.max_distance, safety_factor),
        safety_factor,
        direction,
        pile_measures(px, pm, prof, reference, direction),
        rest,
        None
        if at_time is None
        else flyrock_at_time(flight, at_time, k, reference, direction, fly_kwargs.get("g", G)),
    )
