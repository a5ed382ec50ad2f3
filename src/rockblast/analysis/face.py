"""Face response: first motion, steady (initial) velocity and response time of a face
cluster, velocity versus height, comparison tables and face profiles.

Definitions follow Bermejo et al., "SPH modelling of rock blasting: calibration from bench
face movement data" (published-cases.md §1): a face "fragment" is a cluster of particles moving
together; its initial velocity is the *steady* value of the cluster mean velocity after the
P-wave arrives and the velocity ramps up; the response time is when the cluster mean
reaches 99 % of that steady value. Histories are (t, v) with v the speed or the velocity
component along the outward face normal (:func:`face_speed`), growing positive.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy.signal import savgol_filter

from rockblast.errors import InputError


def face_speed(v, normal=None) -> np.ndarray:
    """Speed |v| of a velocity history (n, dim), or its component v·n̂ along ``normal``."""
    v = np.asarray(v, dtype=float)
    if v.ndim == 1:
        return v.copy()
    if normal is None:
        return np.linalg.norm(v, axis=1)
    n = np.asarray(normal, dtype=float)
    return v @ (n / np.linalg.norm(n))


def _history(t, v):
    t, v = np.asarray(t, float), np.asarray(v, float)
    if t.ndim != 1 or t.shape != v.shape or t.size < 8:
        raise InputError("history", (t.shape, v.shape), "need matching 1-D t, v of >= 8 samples")
    if np.any(np.diff(t) <= 0) or not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
        raise InputError("history", "t", "times must increase and values be finite")
    return t, v


def uniform(t, v):
    """(t, v) on a uniform grid of the median sample spacing (linear interpolation); monitor
    histories sampled every k steps have uneven spacing when dt changes."""
    t, v = _history(t, v)
    dt = float(np.median(np.diff(t)))
    if np.allclose(np.diff(t), dt, rtol=1e-6, atol=0.0):
        return t, v, dt
    tu = t[0] + dt * np.arange(int(np.floor((t[-1] - t[0]) / dt + 1e-9)) + 1)
    return tu, np.interp(tu, t, v), dt


def _odd(k, lo, hi):
    k = int(np.clip(k, lo, hi))
    return k if k % 2 else k - 1


def crossing_time(t, v, level, hold=1) -> float:
    """First time v reaches ``level`` (linear interpolation between samples), counting only a
    crossing after which ``hold`` consecutive samples stay at or above it; nan if never."""
    above = np.asarray(v) >= level
    if hold > 1:
        above = np.concatenate(
            [sliding_window_view(above, hold).all(axis=1), np.zeros(hold - 1, bool)]
        )
    i = int(np.argmax(above))
    if not above[i]:
        return float("nan")
    if i == 0 or not v[i - 1] < level <= v[i]:
        return float(t[i])
    return float(t[i - 1] + (level - v[i - 1]) * (t[i] - t[i - 1]) / (v[i] - v[i - 1]))


#: Displacement that counts as the start of the face's motion (m). ASSUMED: 10 mm, a few
#: pixels of a high-speed video framing a bench face; the tracked motion of Bermejo et al.
#: starts when a fragment is seen to move, which this stands for.
ONSET_DISPLACEMENT = 0.01


def displacement_onset_time(t, x, threshold=ONSET_DISPLACEMENT) -> float:
    """First time the displacement |x(t) − x(t₀)| of a cluster's centre reaches
    ``threshold`` (m), linearly interpolated (:func:`crossing_time`); nan if never. For
    x = x₀ + ½a(t − t₁)² after t₁ this is t₁ + √(2·threshold/a)."""
    t = np.asarray(t, float)
    x = np.asarray(x, float).reshape(len(t), -1)
    return crossing_time(t, np.linalg.norm(x - x[0], axis=1), threshold)


def smooth_history(t, v, window=None):
    """Savitzky–Golay smoothing (quadratic, Savitzky & Golay, Anal. Chem. 36 (1964) 1627) on
    the uniform grid. Default window: a quarter of the 10–90 % rise time of a first, light
    smoothing (N/100 samples), at least 5 samples: short enough to keep the ramp, long
    enough to average noise near the 99 % level. Returns (t, v_smooth, window_samples)."""
    tu, vu, dt = uniform(t, v)
    if window is None:
        v1 = savgol_filter(vu, _odd(tu.size // 100, 5, tu.size), 2, mode="interp")
        top = v1.max()
        rise = crossing_time(tu, v1, 0.9 * top) - crossing_time(tu, v1, 0.1 * top)
        m = _odd(rise / dt / 4 if np.isfinite(rise) else 5, 5, max(5, tu.size // 4))
    else:
        m = _odd(round(window / dt), 5, tu.size)
    return tu, savgol_filter(vu, m, 2, mode="interp"), m


@dataclass(frozen=True)
class Plateau:
    """Steady value ``value`` = mean of v over [start, end]; ``found`` False when no window
    met the flatness test (then the flattest window is returned)."""

    value: float
    start: float
    end: float
    found: bool


def _basis(m):
    """Orthonormal discrete basis of constant, linear, quadratic on m points; the ranges of
    the linear and quadratic members (change across the window per unit coefficient)."""
    q, r = np.linalg.qr(np.vander(np.linspace(-1.0, 1.0, m), 3, increasing=True))
    q = q * np.sign(np.diag(r))
    return q, np.ptp(q[:, 1]), np.ptp(q[:, 2])


def _flatness(v, q, s1, s2, tol, scatter):
    """Slide the window over v: trend = largest change across the window of the fitted
    linear and quadratic parts; bound = max(tol·|mean|, scatter·σ) with σ the residual
    scatter about the fitted quadratic. Ratio trend/bound ≤ 1 means flat."""
    m = q.shape[0]
    c = [np.correlate(v, q[:, k], mode="valid") for k in range(3)]
    ss = np.convolve(v * v, np.ones(m), mode="valid")
    sigma = np.sqrt(np.maximum(ss - c[0] ** 2 - c[1] ** 2 - c[2] ** 2, 0.0) / (m - 3))
    mean = c[0] * q[0, 0]
    trend = np.maximum(np.abs(c[1]) * s1, np.abs(c[2]) * s2)
    bound = np.maximum(tol * np.abs(mean), scatter * sigma)
    return trend / np.where(bound > 0, bound, np.finfo(float).tiny)


def plateau(t, v, window=None, tol=0.01, scatter=3.0) -> Plateau:
    """Steady (initial) face velocity: a robust plateau fit after the ramp-up.

    On the uniform grid a window of length W (default: twice the 10–90 % rise time of the
    smoothed history, so that ringing at the ramp's own period is not taken as flat) slides
    on from the time the smoothed speed first reaches half its maximum. In each window v is
    fitted by least squares with a quadratic; the window is *flat* when neither the linear
    nor the quadratic part changes by more than max(tol·|mean|, scatter·σ) across it (σ:
    residual scatter, so noise and oscillations shorter than W widen the bound instead of
    being taken for a trend). The first flat window then grows in steps of W/2 while the
    whole interval stays flat; where it does not, its start moves on (by at most W in all,
    to shed the end of the ramp). The steady value is the mean of v over the final
    interval, which averages out oscillations; on an exponential approach its bias is
    ≈ (V − v_start)·τ/L, L the interval length.
    """
    tu, vu, dt = uniform(t, v)
    _, vs, _ = smooth_history(t, v)
    top = float(vs.max())
    if not top > 0:
        raise InputError("history", top, "speed never rises above zero")
    i50 = int(np.argmax(vs >= 0.5 * top))
    if window is None:
        window = 2 * (crossing_time(tu, vs, 0.9 * top) - crossing_time(tu, vs, 0.1 * top))
    m = int(np.clip(round(window / dt) + 1, 7, max(7, tu.size - i50)))
    if tu.size - i50 < m:
        raise InputError("history", tu[-1], "record ends before a plateau window fits")
    q, s1, s2 = _basis(m)
    ratio = _flatness(vu[i50:], q, s1, s2, tol, scatter)
    found = bool(np.any(ratio <= 1.0))
    i0 = i50 + (int(np.argmax(ratio <= 1.0)) if found else int(np.argmin(ratio)))
    s, e, step = i0, i0 + m, max(1, m // 2)
    while found and e < tu.size:
        e2 = min(e + step, tu.size)
        if _flat(vu[s:e2], tol, scatter):
            e = e2
        elif s + step <= i0 + m and e2 - s - step >= m:  # shed the ramp's end (≤ W)
            s += step
        else:
            break
    return Plateau(float(vu[s:e].mean()), float(tu[s]), float(tu[e - 1]), found)


def _flat(seg, tol, scatter):
    q, a, b = _basis(seg.size)
    return _flatness(seg, q, a, b, tol, scatter)[0] <= 1.0


def steady_velocity(t, v, **kwargs) -> float:
    """Steady (initial) velocity of a face cluster; see :func:`plateau`."""
    return plateau(t, v, **kwargs).value


def first_motion_time(t, v, steady=None, fraction=0.01, noise_floor=0.0, hold=3) -> float:
    """Arrival of the P-wave / first motion: first time the raw speed exceeds
    max(fraction·V_steady, noise_floor) and stays above for ``hold`` samples (raw, because
    smoothing would anticipate the arrival). For v = V(1 − e^{−(t−t0)/τ}) this is
    t0 + τ ln(1/(1 − fraction))."""
    t, v = _history(t, v)
    steady = steady_velocity(t, v) if steady is None else float(steady)
    return crossing_time(t, v, max(fraction * abs(steady), noise_floor), hold=hold)


def response_time(t, v, steady=None, fraction=0.99, window=None) -> float:
    """Time the cluster mean first reaches ``fraction`` (paper: 99 %) of its steady value,
    on the smoothed history (noise would cross the 99 % level early).
    For v = V(1 − e^{−(t−t0)/τ}): t0 + τ ln(1/(1 − fraction))."""
    steady = steady_velocity(t, v) if steady is None else float(steady)
    tu, vs, _ = smooth_history(t, v, window)
    return crossing_time(tu, vs, fraction * steady)


@dataclass(frozen=True)
class FaceResponse:
    """Face-cluster response; times in s from the history's time origin minus ``t_ref``."""

    steady_velocity: float
    first_motion: float
    response_time: float
    plateau: Plateau


def face_response(
    t,
    v,
    normal=None,
    t_ref=0.0,
    fraction=0.99,
    motion_fraction=0.01,
    noise_floor=0.0,
    **plateau_kwargs,
) -> FaceResponse:
    """Steady velocity, first motion and 99 % response time of one cluster history."""
    s = face_speed(v, normal)
    p = plateau(t, s, **plateau_kwargs)
    return FaceResponse(
        p.value,
        first_motion_time(t, s, p.value, motion_fraction, noise_floor) - t_ref,
        response_time(t, s, p.value, fraction) - t_ref,
        p,
    )


@dataclass(frozen=True)
class QuadraticFit:
    """v = a + b·η + c·η², η = height / bench height. ``convex`` follows the paper's usage
    (a profile bulging out, largest inside the face): c < 0 (mathematically concave)."""

    a: float
    b: float
    c: float
    r2: float

    @property
    def convex(self) -> bool:
        return self.c < 0

    @property
    def eta_peak(self) -> float:
        """η of the extremum −b/(2c) (nan when c = 0)."""
        return -self.b / (2 * self.c) if self.c != 0 else float("nan")

    def __call__(self, eta):
        eta = np.asarray(eta, float)
        return self.a + self.b * eta + self.c * eta**2


def fit_velocity_height(height, velocity, bench_height) -> QuadraticFit:
    """Least-squares quadratic of face velocity versus normalised height η = z/H."""
    eta = np.asarray(height, float) / float(bench_height)
    v = np.asarray(velocity, float)
    if eta.size < 3 or eta.shape != v.shape:
        raise InputError("velocity", v.shape, "need >= 3 (height, velocity) pairs")
    c, b, a = np.polyfit(eta, v, 2)
    res = v - (a + b * eta + c * eta**2)
    tot = np.sum((v - v.mean()) ** 2)
    return QuadraticFit(
        float(a), float(b), float(c), float(1 - np.sum(res**2) / tot) if tot > 0 else 1.0
    )


def percent_errors(value, reference) -> np.ndarray:
    """Signed relative errors 100 (value − reference)/reference (%)."""
    return (
        100.0
        * (np.asarray(value, float) - np.asarray(reference, float))
        / np.asarray(reference, float)
    )


def mape(value, reference) -> float:
    """Mean absolute percentage error (1/n) Σ |value − reference|/|reference| · 100."""
    return float(np.mean(np.abs(percent_errors(value, reference))))


@dataclass(frozen=True)
class Comparison:
    """rockblast values against a measured column (and optionally a model column)."""

    labels: tuple
    value: np.ndarray
    measured: np.ndarray
    error_percent: np.ndarray
    mape_percent: float
    model: np.ndarray | None = None
    model_error_percent: np.ndarray | None = None
    model_mape_percent: float | None = None

    def to_markdown(self, name="value", unit="", digits=2) -> str:
        """Markdown table: row, test, rockblast, error % (, model, model error %), MAPE."""
        u, mod = (f" {unit}" if unit else ""), self.model is not None
        cols = [f"{name} test{u}", f"{name} rockblast{u}", "error %"]
        cols += [f"{name} model{u}", "model error %"] if mod else []
        rows = [["row", *cols], ["---"] * (len(cols) + 1)]
        for k, lab in enumerate(self.labels):
            rows.append(
                [
                    lab,
                    f"{self.measured[k]:.{digits}f}",
                    f"{self.value[k]:.{digits}f}",
                    f"{self.error_percent[k]:+.1f}",
                ]
            )
            rows[-1] += (
                [f"{self.model[k]:.{digits}f}", f"{self.model_error_percent[k]:+.1f}"]
                if mod
                else []
            )
        rows.append(
            ["MAPE", "", "", f"{self.mape_percent:.1f}"]
            + (["", f"{self.model_mape_percent:.1f}"] if mod else [])
        )
        return "\n".join("| " + " | ".join(str(c) for c in r) + " |" for r in rows)


def compare(value, measured, model=None, labels=None) -> Comparison:
    """Per-row signed % errors and MAPE of rockblast ``value`` (and of a reference ``model``
    column, e.g. the paper's LS-DYNA results) against ``measured``."""
    v, m = np.asarray(value, float), np.asarray(measured, float)
    if v.shape != m.shape or v.ndim != 1:
        raise InputError("measured", m.shape, f"needs the shape of the values {v.shape}")
    labels = tuple(range(1, v.size + 1)) if labels is None else tuple(labels)
    if model is None:
        return Comparison(labels, v, m, percent_errors(v, m), mape(v, m))
    md = np.asarray(model, float)
    return Comparison(
        labels, v, m, percent_errors(v, m), mape(v, m), md, percent_errors(md, m), mape(md, m)
    )


@dataclass(frozen=True)
class FaceProfile:
    """Outermost rock position ``front`` (m) for each height bin centred at ``height``;
    nan where a bin holds no rock."""

    height: np.ndarray
    front: np.ndarray


def face_profile(
    x, bin_width, mask=None, height_range=None, direction=1.0, distance_axis=0, height_axis=1
) -> FaceProfile:
    """Face profile at one time: for each height bin, the largest direction·x of the rock
    particles (``mask``), i.e. the outermost particle on the free-face side."""
    x = np.asarray(x, float)
    if mask is not None:
        x = x[np.asarray(mask, bool)]
    z, d = x[:, height_axis], direction * x[:, distance_axis]
    lo, hi = (z.min(), z.max()) if height_range is None else height_range
    nb = max(1, int(np.ceil((hi - lo) / bin_width - 1e-9)))
    edges = lo + bin_width * np.arange(nb + 1)
    k = np.floor((z - lo) / bin_width).astype(np.int64)
    keep = (k >= 0) & (k < nb) | np.isclose(z, hi) & (k == nb)
    front = np.full(nb, -np.inf)
    np.maximum.at(front, np.minimum(k[keep], nb - 1), d[keep])
    front = np.where(np.isfinite(front), direction * front, np.nan)
    return FaceProfile(0.5 * (edges[:-1] + edges[1:]), front)


def face_profile_history(
    snapshots, is_rock, bin_width, height_range, direction=1.0, distance_axis=0, height_axis=1
) -> dict:
    """Face profiles of a run over time ("face profiles over time").

    ``snapshots``: dicts with ``time``, ``x`` and ``id`` (as read by
    :func:`rockblast.io.hdf5.read_snapshot`); ``is_rock``: boolean per particle id (the
    builder's roles). Returns ``{"time_s": (k,), "height_m": (m,), "front_m": (k, m)}``,
    each row the :func:`face_profile` of that time over the same height bins.
    """
    is_rock = np.asarray(is_rock, bool)
    times, fronts, heights = [], [], None
    for snap in snapshots:
        ids = np.asarray(snap["id"], np.int64)
        prof = face_profile(
            np.asarray(snap["x"], float),
            bin_width,
            mask=is_rock[ids],
            height_range=height_range,
            direction=direction,
            distance_axis=distance_axis,
            height_axis=height_axis,
        )
        heights = prof.height
        times.append(float(snap["time"]))
        fronts.append(prof.front)
    if heights is None:
        raise InputError("snapshots", 0, "need at least one snapshot for a face profile")
    return {"time_s": np.array(times), "height_m": heights, "front_m": np.array(fronts)}
