"""Vectorised Dormand–Prince 5(4) integration of the point-trajectory model with drag.

State per fragment: (x, y, vx, vy); drag factor k = ρ_air C_D S / m (1/m) per fragment.
Equation of motion (Bermejo et al., published-cases.md §1):
    dv/dt = g − ½ k |v| v,   g = (0, −g).

Every fragment carries its own time and step size, so many fragments advance together as
NumPy arrays while each keeps its own error control. Between the ends of a step the position
is interpolated by the quintic Hermite polynomial through position, velocity and acceleration
at both ends (error O(h⁶), exact for the drag-free parabola); events are located on it.

Method: Dormand & Prince, "A family of embedded Runge–Kutta formulae", J. Comput. Appl. Math.
6 (1980) 19–26; step control as in Hairer, Nørsett & Wanner, Solving ODEs I, §II.4.
"""

from __future__ import annotations

import numpy as np

# Dormand–Prince 5(4) tableau (1980).
_A = (
    (),
    (1 / 5,),
    (3 / 40, 9 / 40),
    (44 / 45, -56 / 15, 32 / 9),
    (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
    (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656),
    (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84),
)
# 5th-order weights minus the embedded 4th-order weights (the local error estimate).
_E = (71 / 57600, 0.0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40)


def rhs(s: np.ndarray, k: np.ndarray, g: float) -> np.ndarray:
    """Time derivative of states ``s`` (n, 4) under gravity and quadratic drag.

    m dv/dt = m g − ½ ρ_air C_D S |v| v  (point mass with quadratic drag), with k = ρ_air C_D S/m.
    """
    vx, vy = s[:, 2], s[:, 3]
    c = 0.5 * k * np.hypot(vx, vy)
    return np.stack([vx, vy, -c * vx, -g - c * vy], axis=1)


def dp5_step(s, f0, h, k, g):
    """One Dormand–Prince step of sizes ``h`` (n,) from states ``s`` with f0 = rhs(s).

    Returns (5th-order new state, local error estimate, rhs at the new state).
    """
    hh = h[:, None]
    stages = [f0]
    for row in _A[1:]:
        y = s + hh * sum(a * kk for a, kk in zip(row, stages, strict=True) if a != 0.0)
        stages.append(rhs(y, k, g))
    # The last row of _A is the 5th-order solution (FSAL): stages[6] = rhs(new state).
    err = hh * sum(e * kk for e, kk in zip(_E, stages, strict=True) if e != 0.0)
    return y, err, stages[6]


def error_norm(err, s0, s1, rtol, atol):
    """RMS of the error over the state components, scaled by atol + rtol·|state|."""
    scale = atol + rtol * np.maximum(np.abs(s0), np.abs(s1))
    return np.sqrt(np.mean((err / scale) ** 2, axis=1))


def hermite_position(theta, h, s0, f0, s1, f1):
    """Quintic Hermite position at fractions ``theta`` of a step.

    theta (n, q) or (n,); the end data s (n, 4) and f = rhs(s) (n, 4) give position,
    velocity (s[:, 2:]) and acceleration (f[:, 2:]) at both ends. Returns (n, q, 2) or (n, 2).
    """
    t = np.asarray(theta, dtype=float)
    squeeze = t.ndim == 1
    if squeeze:
        t = t[:, None]
    t2, t3 = t * t, t * t * t
    t4, t5 = t3 * t, t3 * t2
    w = (
        1 - 10 * t3 + 15 * t4 - 6 * t5,  # p0
        t - 6 * t3 + 8 * t4 - 3 * t5,  # h v0
        0.5 * (t2 - 3 * t3 + 3 * t4 - t5),  # h² a0
        0.5 * (t3 - 2 * t4 + t5),  # h² a1
        -4 * t3 + 7 * t4 - 3 * t5,  # h v1
        10 * t3 - 15 * t4 + 6 * t5,
    )  # p1
    hh = h[:, None, None]
    terms = (
        s0[:, None, :2],
        hh * s0[:, None, 2:],
        hh**2 * f0[:, None, 2:],
        hh**2 * f1[:, None, 2:],
        hh * s1[:, None, 2:],
        s1[:, None, :2],
    )
    p = sum(wi[..., None] * ti for wi, ti in zip(w, terms, strict=True))
    return p[:, 0, :] if squeeze else p


def hermite_vy(theta, h, s0, f0, s1, f1):
    """Vertical velocity from the derivative of the quintic Hermite position, theta (n,)."""
    t = theta
    t2, t3, t4 = t * t, t * t * t, t**4
    dw = (
        -30 * t2 + 60 * t3 - 30 * t4,
        1 - 18 * t2 + 32 * t3 - 15 * t4,
        0.5 * (2 * t - 9 * t2 + 12 * t3 - 5 * t4),
        0.5 * (3 * t2 - 8 * t3 + 5 * t4),
        -12 * t2 + 28 * t3 - 15 * t4,
        30 * t2 - 60 * t3 + 30 * t4,
    )
    terms = (s0[:, 1], h * s0[:, 3], h**2 * f0[:, 3], h**2 * f1[:, 3], h * s1[:, 3], s1[:, 1])
    return sum(wi * ti for wi, ti in zip(dw, terms, strict=True)) / h


def bisect(fun, lo, hi, iterations=60):
    """Vectorised bisection for fun(theta) = 0 with fun(lo) >= 0 > fun(hi) elementwise."""
    lo, hi = lo.copy(), hi.copy()
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        pos = fun(mid) >= 0.0
        lo = np.where(pos, mid, lo)
        hi = np.where(pos, hi, mid)
    return 0.5 * (lo + hi)


def states_at(p0, v0, k, times, g=9.81, max_step=0.005):
    """States (n, T, 4) at the common times ``times`` (T,), launch at t = 0.

    Fixed steps (each output interval cut into equal steps no longer than ``max_step``), so
    the result is a smooth function of the launch state and k — what a least-squares fit
    with finite-difference Jacobians needs. Dormand–Prince 5th-order steps.
    """
    p0 = np.atleast_2d(np.asarray(p0, dtype=float))
    v0 = np.atleast_2d(np.asarray(v0, dtype=float))
    n = p0.shape[0]
    k = np.broadcast_to(np.asarray(k, dtype=float), (n,)).copy()
    times = np.asarray(times, dtype=float)
    s = np.hstack([p0, v0])
    out = np.empty((n, times.size, 4))
    t = 0.0
    for j, tj in enumerate(times):
        span = tj - t
        m = max(1, int(np.ceil(abs(span) / max_step))) if span != 0 else 0
        h = np.full(n, span / m) if m else None
        for _ in range(m):
            s, _, _ = dp5_step(s, rhs(s, k, g), h, k, g)
        out[:, j] = s
        t = tj
    return out
