"""Flight figures: fragment trajectories from launch to landing over the ground and the
bench outline, and the muck pile (matplotlib on the Agg canvas, as report.figures)."""

from __future__ import annotations

import numpy as np

from rockblast.report.canvas import VERTICAL, _save, new_figure


def path_states(start, velocity, k, times, g=9.81) -> np.ndarray:
    """Positions (n, T, 2) in the section (x, y) on the drag paths at ``times``: 2D launch
    states, or 3D ones (n, 3) flown in full and projected onto the section."""
    from rockblast.ballistics import states_at
    from rockblast.ballistics.flight3d import states_at_3d

    start, velocity = np.atleast_2d(start), np.atleast_2d(velocity)
    if start.shape[1] == 3:
        return states_at_3d(start, velocity, np.asarray(k, float), times, g=g)[:, :, :2]
    return states_at(start, velocity, np.asarray(k, float), times, g=g)[:, :, :2]


def trajectories(start, velocity, k, time_of_flight, end=None, points=200, g=9.81):
    """Flight paths, a list of (m, 2) arrays in the section from launch to landing, under
    gravity and drag (:func:`path_states`, all fragments on one time grid up to the
    longest flight); each path ends at its landing point ``end`` (n, 2) when given, else at
    the state interpolated at its time of flight."""
    start, velocity = np.atleast_2d(start), np.atleast_2d(velocity)
    tof = np.asarray(time_of_flight, float)
    if tof.size == 0:
        return []
    grid = np.linspace(0.0, float(tof.max()), points)
    st = path_states(start, velocity, k, grid, g=g)
    out = []
    for i in range(len(start)):
        m = int(np.searchsorted(grid, tof[i], side="left"))
        last = (
            np.asarray(end[i], float)
            if end is not None
            else np.array([np.interp(tof[i], grid, st[i, :, a]) for a in (0, 1)])
        )
        out.append(np.vstack([st[i, :m], last]))
    return out


def ground_line(ground, x_range, points=400) -> np.ndarray:
    """The ground profile (points (k, 2), sorted by x; the run's ground reaches ±1e7 m)
    sampled over ``x_range``: (points + breaks inside, 2), every x inside the range."""
    g = np.asarray(ground, float)
    g = g[np.argsort(g[:, 0], kind="stable")]
    lo, hi = float(x_range[0]), float(x_range[1])
    inside = g[(g[:, 0] > lo) & (g[:, 0] < hi), 0]
    x = np.unique(np.concatenate([np.linspace(lo, hi, points), inside]))
    return np.column_stack([x, np.interp(x, g[:, 0], g[:, 1])])


def plot_trajectories(
    start,
    velocity,
    k,
    time_of_flight,
    path=None,
    landed=None,
    ground=None,
    reference=0.0,
    n_max=150,
    end=None,
    title=None,
    roof=None,
    bench=None,
):
    """Flyrock paths from launch to landing (the ``n_max`` that land farthest from
    ``reference``), the ground profile (points (k, 2)) over the plotted range, the bench
    outline before the blast (``bench``: a closed polygon (k, 2)), a heading's roof
    (height) and the landing points."""
    start, velocity = np.atleast_2d(start), np.atleast_2d(velocity)
    tof = np.asarray(time_of_flight, float)
    landed = np.ones(len(tof), bool) if landed is None else np.asarray(landed, bool)
    idx = np.flatnonzero(landed & np.isfinite(tof))
    fig, ax = new_figure((7.2, 4.0))
    ax = ax[0, 0]
    xs, ys = [reference], []
    if idx.size:
        paths = trajectories(
            start[idx],
            velocity[idx],
            np.asarray(k)[idx],
            tof[idx],
            None if end is None else np.asarray(end)[idx],
        )
        ends = np.array([p[-1] for p in paths])
        far = np.argsort(-(ends[:, 0] - reference))[:n_max]
        for i in far:
            ax.plot(paths[i][:, 0], paths[i][:, 1], color="C0", lw=0.6, alpha=0.6)
        ax.plot(ends[far, 0], ends[far, 1], ".", color="C3", ms=3, label="landing")
        xs += [paths[i][:, 0] for i in far]
        ys += [paths[i][:, 1] for i in far]
    if bench is not None:
        b = np.asarray(bench, float)
        b = np.vstack([b, b[:1]])
        ax.plot(b[:, 0], b[:, 1], color="0.55", lw=1.0, label="bench before the blast")
        xs.append(b[:, 0])
        ys.append(b[:, 1])
    x_all = np.concatenate([np.atleast_1d(x) for x in xs])
    xr = (float(x_all.min()) - 2.0, float(x_all.max()) + 2.0)
    if x_all.max() - x_all.min() < 1e-9:
        xr = (reference - 1.0, reference + 1.0)
    if ground is not None:
        gl = ground_line(ground, xr)
        ax.plot(gl[:, 0], gl[:, 1], color="0.3", lw=1.5, label="ground")
        ys.append(gl[:, 1])
    if roof is not None:
        ax.axhline(float(roof), color="0.45", lw=1.5, ls="--", label="roof")
        ys.append(np.array([float(roof)]))
    ax.set_xlim(*xr)
    if ys:
        y_all = np.concatenate(ys)
        pad = 0.05 * max(float(np.ptp(y_all)), 1.0)
        ax.set_ylim(float(y_all.min()) - pad, float(y_all.max()) + pad)
    ax.set_xlabel("x (m)")
    ax.set_ylabel(VERTICAL)
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    ax.set_title(
        title or f"Flyrock trajectories ({min(idx.size, n_max)} of {len(tof)} flown fragments)"
    )
    return _save(fig, path)


def plot_pile(x, height, path=None, ground=None, slope=None, title=None):
    """Muck-pile height against distance; ``ground`` (same x) adds the ground elevation
    (the surface is then ground + height); ``slope``: a summary ``pile`` dict to annotate
    (slope_deg, range_m)."""
    x, h = np.asarray(x, float), np.asarray(height, float)
    g = np.zeros_like(x) if ground is None else np.asarray(ground, float)
    fig, ax = new_figure((7.2, 3.4))
    ax = ax[0, 0]
    ax.fill_between(x, g, g + h, step="mid", color="C1", alpha=0.6, label="pile")
    ax.plot(x, g, color="0.3", lw=1, label="ground")
    text = []
    if slope and slope.get("slope_deg") is not None:
        text.append(f"slope {slope['slope_deg']:.1f}°")
    if slope and slope.get("range_m") is not None:
        text.append(f"range {slope['range_m']:.1f} m")
    ax.set_xlabel("x (m)")
    ax.set_ylabel(VERTICAL)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title(title or ("Muck pile" + (f" ({', '.join(text)})" if text else "")))
    return _save(fig, path)


def plot_landing_plan(end, end_z, mass, landed=None, reference=0.0, width=None, path=None,
                      title=None):  # fmt: skip
    """Plan view of a 3D run's landings: each landed fragment at (x, z), its marker area
    by mass; the face line x = ``reference``; the modelled slice 0 ≤ z ≤ ``width``."""
    x = np.asarray(end, float).reshape(-1, 2)[:, 0]
    z = np.asarray(end_z, float)
    m = np.asarray(mass, float)
    ok = np.ones(x.size, bool) if landed is None else np.asarray(landed, bool)
    if not ok.any():
        return False
    fig, ax = new_figure((7.2, 4.0))
    ax = ax[0, 0]
    size = 4.0 + 60.0 * m[ok] / m[ok].max()
    ax.scatter(x[ok], z[ok], s=size, color="C3", alpha=0.6, lw=0, label="landing (area ∝ mass)")
    ax.axvline(float(reference), color="0.3", lw=1.2, label="face toe")
    if width is not None:
        for zz in (0.0, float(width)):
            ax.axhline(zz, color="0.55", lw=0.8, ls="--")
        ax.plot([], [], color="0.55", lw=0.8, ls="--", label="modelled slice")
    ax.set_xlabel("x, out of the face (m)")
    ax.set_ylabel("z, along the row (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title(title or f"Landing points in plan ({int(ok.sum())} fragments)")
    return _save(fig, path)
