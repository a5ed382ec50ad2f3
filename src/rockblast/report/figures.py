"""Report figures (matplotlib on the Agg canvas, saved as PNG; no display needed).

Every function takes plain arrays (SI, times in s unless the name says ms), draws one
figure, saves it to ``path`` and returns the Figure. Reference (test / published model)
points come in as a :class:`~rockblast.report.references.FaceReference`, never from here.
"""

from __future__ import annotations

import numpy as np

from rockblast.analysis.face import fit_velocity_height
from rockblast.report.canvas import DPI, VERTICAL, _save, new_figure

MAX_POINTS = 150_000  # particles drawn per map panel (a random subset beyond this)


def quadratic_text(fit) -> str:
    """ "a + bη − cη²" of a :class:`~rockblast.analysis.face.QuadraticFit`."""
    sign = lambda x: "+" if x >= 0 else "−"
    return f"{fit.a:.2f} {sign(fit.b)} {abs(fit.b):.2f}η {sign(fit.c)} {abs(fit.c):.2f}η²"


def _quadratic(ax, eta, v, bench_height, style, label):
    """Least-squares quadratic v(η) drawn over [min η, max η] (needs 3 points)."""
    if np.count_nonzero(np.isfinite(v)) < 3:
        return None
    ok = np.isfinite(v)
    fit = fit_velocity_height(eta[ok] * bench_height, v[ok], bench_height)
    g = np.linspace(eta[ok].min(), eta[ok].max(), 100)
    ax.plot(g, fit(g), style, lw=1.2, label=f"{label}: {quadratic_text(fit)} (R² {fit.r2:.2f})")
    return fit


def plot_velocity_height(height, velocity, bench_height, path=None, reference=None, title=None):
    """Face velocity against normalised height η = z/H with the quadratic fit; with a
    ``reference``, the test and published-model points (and the test's fit)."""
    fig, ax = new_figure()
    ax = ax[0, 0]
    eta, v = np.asarray(height, float) / bench_height, np.asarray(velocity, float)
    ax.plot(eta, v, "o", color="C0", label="rockblast")
    _quadratic(ax, eta, v, bench_height, "-", "rockblast fit")
    if reference is not None:
        er = np.asarray(reference.height_m) / reference.bench_height_m
        ax.plot(er, reference.velocity_test_m_s, "s", color="k", mfc="none", label="test")
        _quadratic(
            ax,
            er,
            np.asarray(reference.velocity_test_m_s),
            reference.bench_height_m,
            "k--",
            "test fit",
        )
        ax.plot(
            er,
            reference.velocity_model_m_s,
            "^",
            color="C3",
            mfc="none",
            label=reference.model_label,
        )
    ax.set_xlabel("normalised height η = z / H")
    ax.set_ylabel("initial face velocity (m/s)")
    ax.set_xlim(0, 1)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title(title or "Face velocity versus height")
    return _save(fig, path)


def plot_response_burden(
    burden, response_ms, path=None, reference=None, first_motion_ms=None, title=None
):
    """Response time (99 % of the steady velocity) against burden; optionally the first
    motion, and the reference's test and model points."""
    fig, ax = new_figure()
    ax = ax[0, 0]
    ax.plot(burden, response_ms, "o", color="C0", label="rockblast, 99 % time")
    if first_motion_ms is not None:
        ax.plot(
            burden, first_motion_ms, "o", color="C0", mfc="none", label="rockblast, first motion"
        )
    if reference is not None:
        ax.plot(
            reference.burden_m, reference.response_test_ms, "s", color="k", mfc="none", label="test"
        )
        ax.plot(
            reference.burden_m,
            reference.response_model_ms,
            "^",
            color="C3",
            mfc="none",
            label=reference.model_label,
        )
    ax.set_xlabel("burden (m)")
    ax.set_ylabel("time (ms)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title(title or "Response time versus burden")
    return _save(fig, path)


def plot_velocity_history(
    t,
    v,
    path=None,
    steady=None,
    first_motion=None,
    response=None,
    name="cluster",
    plateau_found=True,
    title=None,
):
    """A cluster's mean speed |v| against time (ms) with its steady value, first motion and
    99 % time marked (s; as the analysis found them). ``plateau_found`` False: the "steady"
    value is only the flattest window's mean; the figure says so and marks the speed at the
    end of the record instead."""
    t = np.asarray(t, float)
    v = np.asarray(v, float)
    s = np.linalg.norm(v, axis=1) if v.ndim == 2 else v
    fig, ax = new_figure()
    ax = ax[0, 0]
    ax.plot(1e3 * t, s, color="C0", lw=1.2, label=f"{name}: mean speed")
    if steady is not None and np.isfinite(steady):
        what = "steady" if plateau_found else "no plateau: flattest window"
        ax.axhline(steady, color="k", ls="--", lw=1, label=f"{what} {steady:.2f} m/s")
        if plateau_found:
            ax.axhline(0.99 * steady, color="0.5", ls=":", lw=1, label="99 % of steady")
    if not plateau_found and s.size:
        ax.plot(1e3 * t[-1], s[-1], "o", color="C3", label=f"end of record {s[-1]:.2f} m/s")
    if first_motion is not None and np.isfinite(first_motion):
        ax.axvline(
            1e3 * first_motion, color="C2", lw=1, label=f"first motion {1e3 * first_motion:.1f} ms"
        )
    if response is not None and np.isfinite(response):
        ax.axvline(1e3 * response, color="C3", lw=1, label=f"99 % time {1e3 * response:.1f} ms")
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("speed (m/s)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    head = title or f"Velocity history of {name}"
    ax.set_title(head if plateau_found else f"{head}\n(no steady plateau in the record)")
    return _save(fig, path)


#: Marker diameter / particle spacing: > √2 so that the discs of a square lattice cover it.
COVER = 1.6
#: Smallest marker diameter in pixels (a smaller disc is antialiased to a pale dot).
MIN_PIXELS = 1.5


def marker_area(ax, fig, spacing, x_range, dpi=DPI):
    """Scatter marker area (pt², scalar or one per particle) of a disc COVER × ``spacing``
    wide at the axes' scale, at least MIN_PIXELS wide at ``dpi``."""
    width_pt = ax.get_position().width * fig.get_figwidth() * 72.0
    d = COVER * np.asarray(spacing, float) * width_pt / max(x_range, 1e-12)
    return np.clip(d, MIN_PIXELS * 72.0 / dpi, 40.0) ** 2


def particle_spacing(snap: dict, default: float, dim: int = 2) -> np.ndarray:
    """Size of each particle, (m/ρ)^(1/dim) (its area per unit thickness in 2D), so graded
    resolutions draw fine particles small; ``default`` where mass or density is missing."""
    if "mass" in snap and "rho" in snap:
        vol = np.asarray(snap["mass"], float) / np.asarray(snap["rho"], float)
        return np.where(vol > 0, np.abs(vol) ** (1.0 / dim), default)
    return np.full(len(snap["x"]), default)


def snapshot_field(snap: dict, name: str):
    """A scalar per particle: ``speed`` (|v|) or any scalar field of the snapshot."""
    if name == "speed":
        return np.linalg.norm(np.asarray(snap["v"], float), axis=1)
    return None if name not in snap else np.asarray(snap[name], float).reshape(-1)


def _subset(n, max_points, seed=0):
    if n <= max_points:
        return np.arange(n)
    return np.sort(np.random.default_rng(seed).choice(n, max_points, replace=False))


def section_layer(snap: dict, z: float) -> dict:
    """The snapshot restricted to its particles within 0.75 spacing of the plane z (3D;
    a 2D snapshot is returned as it is)."""
    x = np.asarray(snap["x"], float)
    if x.shape[1] < 3:
        return snap
    keep = np.abs(x[:, 2] - z) <= 0.75 * particle_spacing(snap, 0.0, dim=3)
    n = x.shape[0]
    return {
        k: (np.asarray(v)[keep] if isinstance(v, np.ndarray | list) and len(v) == n else v)
        for k, v in snap.items()
    }


def plot_maps(
    snapshots,
    path=None,
    fields=("speed", "damage"),
    limits=None,
    max_points=MAX_POINTS,
    title=None,
    z_section=None,
):
    """Particle positions coloured by ``fields`` (columns) at each snapshot (rows), equal
    aspect. ``snapshots``: dicts as :func:`rockblast.io.hdf5.read_snapshot` returns.
    Speed colours run to the 99th percentile over all panels (the detonation products'
    peak would otherwise wash the rock out); damage 0…1. ``z_section`` (3D): only the
    particles of the layer nearest the plane z = z_section (within 0.75 of their spacing,
    which holds one lattice layer), a section instead of the x–y projection of all."""
    if z_section is not None:
        snapshots = [section_layer(s, z_section) for s in snapshots]
    fields = [f for f in fields if all(snapshot_field(s, f) is not None for s in snapshots)]
    fig, axes = new_figure((5.2 * len(fields), 3.2 * len(snapshots)), len(snapshots), len(fields))
    x_all = np.concatenate([np.asarray(s["x"])[:, :2] for s in snapshots])
    lo, hi = (x_all.min(0), x_all.max(0)) if limits is None else map(np.asarray, limits)
    for j, f in enumerate(fields):
        vals = [snapshot_field(s, f) for s in snapshots]
        vmax = 1.0 if f == "damage" else float(np.nanpercentile(np.concatenate(vals), 99))
        cmap = "inferno" if f == "damage" else "viridis"
        for i, s in enumerate(snapshots):
            ax = axes[i, j]
            x = np.asarray(s["x"], float)[:, :2]
            sel = _subset(len(x), max_points)
            ax.set_xlim(lo[0], hi[0])
            ax.set_ylim(lo[1], hi[1])
            ax.set_aspect("equal")
            # a subset draws each particle larger so that the rock still looks continuous
            dim = np.asarray(s["x"]).shape[1]
            sp = particle_spacing(s, (hi[0] - lo[0]) / 300, dim)[sel] * np.sqrt(len(x) / sel.size)
            sc = ax.scatter(
                x[sel, 0],
                x[sel, 1],
                c=vals[i][sel],
                s=marker_area(ax, fig, sp, hi[0] - lo[0]),
                cmap=cmap,
                vmin=0.0,
                vmax=max(vmax, 1e-12),
                linewidths=0,
                rasterized=True,
            )
            ax.set_title(
                f"{'velocity magnitude' if f == 'speed' else f} at {1e3 * s['time']:.1f} ms",
                fontsize=9,
            )
            ax.set_xlabel("x (m)")
            ax.set_ylabel(VERTICAL)
        fig.colorbar(sc, ax=axes[:, j], shrink=0.8, label="speed (m/s)" if f == "speed" else f)
    if title:
        fig.suptitle(title, fontsize=10)
    return _save(fig, path)


# The flight figures live in report/flight_figures.py (this module stays short); they are
# re-exported here, where they have always been imported from.
from rockblast.report.flight_figures import (  # noqa: E402  (after this module's own)
    ground_line,
    plot_landing_plan,
    plot_pile,
    plot_trajectories,
    trajectories,
)

__all__ = [
    "VERTICAL",
    "ground_line",
    "marker_area",
    "new_figure",
    "particle_spacing",
    "plot_landing_plan",
    "plot_maps",
    "plot_pile",
    "plot_response_burden",
    "plot_trajectories",
    "plot_velocity_height",
    "plot_velocity_history",
    "snapshot_field",
    "trajectories",
]
