"""Flight of fragments to impact on a ground profile (point-trajectory model with drag).

    m dv/dt = m g − ½ ρ_air C_D S |v| v            (Bermejo et al.; published-cases.md §1)

k = ρ_air C_D S / m is the drag factor (1/m). Positions are (x, y): x horizontal, y up,
the plane of flight (the paper's (z, y)). The landing is the first crossing of the path with
the ground polyline, located on the step's quintic Hermite interpolant by bisection and then
reached by an exact Runge–Kutta step, not taken from the last step. Without drag the flight
is solved in closed form (the parabola) unless ``method="integrate"``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rockblast.ballistics import integrator as rk
from rockblast.ballistics.ground import GroundProfile
from rockblast.errors import InputError

G = 9.81
#: Samples of the interpolant per step when looking for a ground crossing.
_SAMPLES = 16


@dataclass(frozen=True, eq=False)
class Landing:
    """Impact of n fragments; every field is an (n,) array. ``landed`` is False where the
    fragment had not hit the ground by ``t_max`` (its fields then hold the state at t_max)."""

    x: np.ndarray
    y: np.ndarray
    t: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    x0: np.ndarray
    y0: np.ndarray
    max_height: np.ndarray
    segment: np.ndarray
    landed: np.ndarray

    @property
    def range(self) -> np.ndarray:
        """Horizontal distance from launch to landing (m)."""
        return np.abs(self.x - self.x0)

    @property
    def speed(self) -> np.ndarray:
        """Impact speed (m/s)."""
        return np.hypot(self.vx, self.vy)

    @property
    def angle_deg(self) -> np.ndarray:
        """Impact angle below the horizontal (deg)."""
        return np.degrees(np.arctan2(-self.vy, np.abs(self.vx)))


def sphere(diameter, density):
    """Mass (kg) and frontal area (m²) of spheres: m = ρπd³/6, S = πd²/4."""
    d = np.asarray(diameter, dtype=float)
    return density * np.pi * d**3 / 6.0, np.pi * d**2 / 4.0


def drag_factor(mass, area, cd, air_density=1.2):
    """k = ρ_air C_D S / m (1/m), the constant of the drag term ½ k |v| v."""
    return (
        air_density
        * np.asarray(cd, dtype=float)
        * np.asarray(area, float)
        / np.asarray(mass, float)
    )


def launch(speed, angle_deg):
    """Velocity components (vx, vy) of a launch at ``angle_deg`` above the horizontal."""
    a = np.radians(angle_deg)
    return np.stack([speed * np.cos(a), speed * np.sin(a)], axis=-1)


def _as_states(positions, velocities):
    p = np.atleast_2d(np.asarray(positions, dtype=float))
    v = np.atleast_2d(np.asarray(velocities, dtype=float))
    if p.shape[-1] != 2 or v.shape[-1] != 2 or p.ndim != 2 or v.ndim != 2:
        raise InputError("positions/velocities", (p.shape, v.shape), "expected (n, 2) arrays")
    p, v = np.broadcast_arrays(p, v)
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(v))):
        raise InputError("positions/velocities", "non-finite", "must be finite numbers")
    return p.copy(), v.copy()


def fly(
    positions,
    velocities,
    mass=None,
    area=None,
    cd=0.0,
    air_density=1.2,
    ground=None,
    g=G,
    *,
    k=None,
    method="auto",
    rtol=1e-10,
    atol=1e-10,
    t_max=600.0,
    h_max=0.1,
) -> Landing:
    """Fly n fragments from ``positions`` (n, 2) with ``velocities`` (n, 2) to the ground.

    Drag from ``mass`` (n,), frontal ``area`` (n,), drag coefficient ``cd`` and
    ``air_density`` — or directly from the drag factor ``k`` (n,) = ρ_air C_D S/m.
    ``ground``: a :class:`GroundProfile` (default: flat at y = 0). ``method``: "auto"
    (closed form where k = 0), "integrate" or "analytic" (drag ignored: k must be 0).
    """
    p, v = _as_states(positions, velocities)
    n = p.shape[0]
    ground = GroundProfile.flat(0.0) if ground is None else ground
    if k is None:
        if mass is None or area is None or np.all(np.asarray(cd) == 0):
            k = np.zeros(n)
        else:
            if np.any(np.asarray(mass) <= 0) or np.any(np.asarray(area) < 0):
                raise InputError("mass/area", (mass, area), "mass must be > 0, area >= 0")
            k = drag_factor(mass, area, cd, air_density)
    k = np.broadcast_to(np.asarray(k, dtype=float), (n,)).copy()
    if np.any(~np.isfinite(k)) or np.any(k < 0):
        raise InputError("drag factor", k, "must be finite and >= 0")
    below = p[:, 1] < ground.height(p[:, 0], top=False) - 1e-9 * (1 + np.abs(p[:, 1]))
    if np.any(below):
        raise InputError("positions", p[below][0].tolist(), "launch point is below the ground")
    if method not in ("auto", "integrate", "analytic"):
        raise InputError("method", method, "use 'auto', 'integrate' or 'analytic'")
    if method == "analytic" and np.any(k > 0):
        raise InputError("method", method, "closed form only without drag (k = 0)")
    if method == "analytic" or (method == "auto" and np.all(k == 0)):
        return fly_vacuum(p, v, ground, g)
    return _fly_integrated(p, v, k, ground, g, rtol, atol, t_max, h_max)


def fly_vacuum(positions, velocities, ground=None, g=G) -> Landing:
    """Drag-free flight in closed form: first crossing of the parabola
    p(t) = p0 + v0 t − ½ g t² ŷ with the ground segments (roots of a quadratic)."""
    p, v = _as_states(positions, velocities)
    ground = GroundProfile.flat(0.0) if ground is None else ground
    a, b = ground.segments
    d = b - a
    # side(t) = cross(d, p(t) − a) = A t² + B t + C for every (fragment, segment).
    C = d[:, 0] * (p[:, None, 1] - a[:, 1]) - d[:, 1] * (p[:, None, 0] - a[:, 0])
    B = d[:, 0] * v[:, None, 1] - d[:, 1] * v[:, None, 0]
    A = np.broadcast_to(-0.5 * g * d[:, 0], C.shape)
    roots = _quadratic_roots(A, B, C)  # (n, m, 2), nan where none
    with np.errstate(invalid="ignore"):
        t = roots
        # entering: side'(t) < 0, or side' = 0 with side'' = 2A < 0 (a fragment at rest on
        # the ground, or launched level from it, lands at once instead of never)
        rate = 2 * A[..., None] * t + B[..., None]
        entering = (rate < 0) | ((rate == 0) & (A[..., None] < 0))
        pos = p[:, None, None, :] + v[:, None, None, :] * t[..., None]
        pos[..., 1] -= 0.5 * g * t**2
        u = np.einsum("nmrj,mj->nmr", pos - a[None, :, None, :], d) / np.sum(d * d, 1)[:, None]
        ok = (t >= 0) & entering & (u >= -1e-12) & (u <= 1 + 1e-12)
    t = np.where(ok, t, np.inf).reshape(p.shape[0], -1)
    best = np.argmin(t, axis=1)
    tl = t[np.arange(p.shape[0]), best]
    landed = np.isfinite(tl)
    tl = np.where(landed, tl, np.nan)
    vx, vy = v[:, 0], v[:, 1] - g * tl
    apex = np.where(v[:, 1] > 0, p[:, 1] + v[:, 1] ** 2 / (2 * g), p[:, 1])
    return Landing(
        x=p[:, 0] + v[:, 0] * tl,
        y=p[:, 1] + v[:, 1] * tl - 0.5 * g * tl**2,
        t=tl,
        vx=vx,
        vy=vy,
        x0=p[:, 0].copy(),
        y0=p[:, 1].copy(),
        max_height=apex,
        segment=np.where(landed, best // 2, -1),
        landed=landed,
    )


def _quadratic_roots(A, B, C):
    """Real roots of A t² + B t + C (linear where A = 0), stable form; (…, 2), nan if none."""
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = B * B - 4 * A * C
        sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
        q = -0.5 * (B + np.where(B >= 0, sq, -sq))
        quad = np.stack([q / A, C / q], axis=-1)
        lin = np.stack([-C / B, np.full_like(C, np.nan)], axis=-1)
        return np.where((A == 0)[..., None], lin, quad)


def _fly_integrated(p, v, k, ground, g, rtol, atol, t_max, h_max) -> Landing:
    n = p.shape[0]
    s = np.hstack([p, v])
    f = rk.rhs(s, k, g)
    t = np.zeros(n)
    speed = np.hypot(v[:, 0], v[:, 1])
    h = np.minimum(h_max, 0.01 * (speed + 1.0) / g)
    active = np.ones(n, dtype=bool)
    out = {
        "state": s.copy(),
        "t": np.full(n, np.nan),
        "seg": np.full(n, -1),
        "apex": p[:, 1].copy(),
    }
    landed = np.zeros(n, dtype=bool)
    theta = np.linspace(0.0, 1.0, _SAMPLES + 1)
    for _ in range(1_000_000):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        hi = np.minimum(h[idx], t_max - t[idx])
        s0, f0, ki = s[idx], f[idx], k[idx]
        s1, err, f1 = rk.dp5_step(s0, f0, hi, ki, g)
        with np.errstate(over="ignore", invalid="ignore"):
            en = rk.error_norm(err, s0, s1, rtol, atol)
        en = np.where(np.isfinite(en), en, np.inf)  # an overflowing trial step: shrink it
        acc = en <= 1.0
        factor = np.clip(0.9 * np.where(en > 0, en, 1e-10) ** -0.2, 0.2, 5.0)
        h[idx] = np.minimum(h_max, hi * np.where(acc, factor, np.minimum(factor, 1.0)))
        a_idx = idx[acc]
        if a_idx.size == 0:
            continue
        s0, f0, s1, f1, ha, ka = s0[acc], f0[acc], s1[acc], f1[acc], hi[acc], ki[acc]
        th_land, seg = _first_crossing(ground, theta, ha, s0, f0, s1, f1)
        _apex(out["apex"], a_idx, th_land, ha, s0, f0, s1, f1)
        hit = np.isfinite(th_land)
        if np.any(hit):
            j = a_idx[hit]
            hl = th_land[hit] * ha[hit]
            sl, _, fl = rk.dp5_step(s0[hit], f0[hit], hl, ka[hit], g)
            dt = _onto_ground(ground, seg[hit], sl)
            sl = sl + dt[:, None] * fl  # one Newton step puts the point on the segment
            out["state"][j], out["t"][j], out["seg"][j] = sl, t[j] + hl + dt, seg[hit]
            landed[j] = True
            active[j] = False
        go = a_idx[~hit]
        s[go], f[go], t[go] = s1[~hit], f1[~hit], t[go] + ha[~hit]
        done = go[t[go] >= t_max * (1 - 1e-15)]
        active[done] = False
        out["state"][done], out["t"][done] = s[done], t[done]
    st = out["state"]
    return Landing(
        x=st[:, 0],
        y=st[:, 1],
        t=out["t"],
        vx=st[:, 2],
        vy=st[:, 3],
        x0=p[:, 0],
        y0=p[:, 1],
        max_height=out["apex"],
        segment=out["seg"],
        landed=landed,
    )


def _first_crossing(ground, theta, h, s0, f0, s1, f1):
    """Earliest fraction of each step where the path enters the ground, nan where none."""
    n = h.size
    best = np.full(n, np.nan)
    seg = np.full(n, -1)
    # Over a step the path stays within |a|max h²/8 of its chord (factor 4 for safety): only
    # steps whose inflated bounding box meets a segment's box are examined closely.
    acc = np.maximum(np.hypot(f0[:, 2], f0[:, 3]), np.hypot(f1[:, 2], f1[:, 3]))
    pad = 4.0 * acc * h * h / 8.0
    lo = np.minimum(s0[:, :2], s1[:, :2]) - pad[:, None]
    hi = np.maximum(s0[:, :2], s1[:, :2]) + pad[:, None]
    a, b = ground.segments
    slo, shi = np.minimum(a, b), np.maximum(a, b)
    near = np.any(np.all((lo[:, None, :] <= shi) & (hi[:, None, :] >= slo), axis=2), axis=1)
    idx = np.flatnonzero(near)
    if idx.size:
        b_i, s_i = _crossing(ground, theta, h[idx], s0[idx], f0[idx], s1[idx], f1[idx])
        best[idx], seg[idx] = b_i, s_i
    return best, seg


def _crossing(ground, theta, h, s0, f0, s1, f1):
    n = h.size
    pts = rk.hermite_position(np.broadcast_to(theta, (n, theta.size)), h, s0, f0, s1, f1)
    side = ground.side(pts)  # (n, q, m)
    cand = (side[:, :-1, :] >= 0) & (side[:, 1:, :] < 0)
    if np.any(cand):
        # Skip crossings of a segment's line well outside the segment: between samples the
        # path departs from its chord by at most |a| Δt²/8 (factor 4 for safety).
        u = ground.along(pts)
        a, b = ground.segments
        acc = np.maximum(np.hypot(f0[:, 2], f0[:, 3]), np.hypot(f1[:, 2], f1[:, 3]))
        sag = 4.0 * acc * (h * (theta[1] - theta[0])) ** 2 / 8.0
        margin = sag[:, None, None] / np.hypot(*(b - a).T) + 1e-9
        lo = np.minimum(u[:, :-1, :], u[:, 1:, :])
        hi = np.maximum(u[:, :-1, :], u[:, 1:, :])
        cand &= (hi >= -margin) & (lo <= 1.0 + margin)
    best = np.full(n, np.nan)
    seg = np.full(n, -1)
    if not np.any(cand):
        return best, seg
    fi, qi, mi = np.nonzero(cand)
    a, b = ground.segments
    a, d = a[mi], b[mi] - a[mi]

    def side_at(th):
        q = rk.hermite_position(th, h[fi], s0[fi], f0[fi], s1[fi], f1[fi]) - a
        return d[:, 0] * q[:, 1] - d[:, 1] * q[:, 0]

    root = rk.bisect(side_at, theta[qi], theta[qi + 1])
    q = rk.hermite_position(root, h[fi], s0[fi], f0[fi], s1[fi], f1[fi]) - a
    u = (q[:, 0] * d[:, 0] + q[:, 1] * d[:, 1]) / np.sum(d * d, axis=1)
    ok = (u >= -1e-12) & (u <= 1 + 1e-12)
    fi, root, mi = fi[ok], root[ok], mi[ok]
    order = np.lexsort((root, fi))  # by fragment, then earliest first
    fi, root, mi = fi[order], root[order], mi[order]
    first = np.ones(fi.size, dtype=bool)
    first[1:] = fi[1:] != fi[:-1]
    best[fi[first]], seg[fi[first]] = root[first], mi[first]
    return best, seg


def _onto_ground(ground, seg, s):
    """Time shift −side/(d side/dt) that moves states ``s`` onto their segments' lines."""
    a, b = ground.segments
    d = b[seg] - a[seg]
    q = s[:, :2] - a[seg]
    side = d[:, 0] * q[:, 1] - d[:, 1] * q[:, 0]
    rate = d[:, 0] * s[:, 3] - d[:, 1] * s[:, 2]
    return np.where(rate != 0, -side / np.where(rate != 0, rate, 1.0), 0.0)


def _apex(apex, idx, th_land, h, s0, f0, s1, f1):
    """Record the top of the path where vy changes sign within the (flown part of the) step."""
    end = np.where(np.isfinite(th_land), th_land, 1.0)
    vy_end = rk.hermite_vy(end, h, s0, f0, s1, f1)
    m = (s0[:, 3] > 0) & (vy_end <= 0)
    if not np.any(m):
        return
    sel = (h[m], s0[m], f0[m], s1[m], f1[m])
    th = rk.bisect(lambda x: rk.hermite_vy(x, *sel), np.zeros(m.sum()), end[m])
    y = rk.hermite_position(th, *sel)[:, 1]
    apex[idx[m]] = np.maximum(apex[idx[m]], y)
