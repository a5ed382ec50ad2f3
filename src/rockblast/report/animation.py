"""Animated GIF of a blast: the SPH snapshots (particles coloured by speed) and, when the
run handed fragments off to ballistic flight, their flight to the ground.

Kept small on purpose: at most ``max_frames`` frames (default 80), a fixed subset of at
most ``max_points`` particles (chosen by stable id so that the same particles appear in
every frame), a small canvas; if the file still exceeds ``max_bytes`` (5 MB) it is
rewritten with fewer frames at a lower resolution. matplotlib draws the frames (blitting
the moving artists over a static background) and Pillow writes the GIF, as matplotlib's
PillowWriter does, without redrawing axes and labels for every frame.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rockblast.io.hdf5 import list_snapshots, read_snapshot
from rockblast.report.figures import marker_area, particle_spacing

MAX_FRAMES = 80
MAX_BYTES = 5_000_000
#: Particles slower than this at hand-off are drawn as the standing rock in the flight phase.
STANDING_SPEED = 1.0


def _keep(snap, max_points):
    ids = np.asarray(snap.get("id", np.arange(len(snap["x"]))), np.int64)
    stride = max(1, int(np.ceil(len(ids) / max_points)))
    return ids % stride == 0


def _frames(n_snap, flight, max_frames):
    """(snapshot indices, number of flight frames): a third of the frames for the flight."""
    n_fly = 0 if flight is None or not len(flight.get("start", [])) else max_frames // 3
    n_sph = max(1, min(n_snap, max_frames - n_fly))
    return np.unique(np.round(np.linspace(0, n_snap - 1, n_sph)).astype(int)), n_fly


def flight_positions(flight, times):
    """Fragment positions (n, T, 2) at ``times`` after hand-off: flying under gravity and
    drag, then resting at the landing point once their time of flight has passed."""
    from rockblast.report.flight_figures import path_states

    start = flight.get("start_3d", flight["start"])
    st = path_states(start, flight.get("velocity_3d", flight["velocity"]), flight["k"], times)
    tof = np.asarray(flight["time_of_flight"], float)
    done = times[None, :] >= tof[:, None]
    end = np.asarray(flight["end"], float)
    return np.where(done[:, :, None], end[:, None, :], st)


#: Axes and colour-bar rectangles (figure fractions): the bar's label needs the last 8 %.
AXES = (0.10, 0.13, 0.74, 0.76)
COLORBAR = (0.86, 0.13, 0.02, 0.76)
#: In the flight frames (no colour bar) the axes take its place too.
FLIGHT_AXES = (0.10, 0.13, 0.86, 0.76)
SKY, ROCK = "#eef3f8", "#d9cbb5"


def _canvas(size, dpi):
    """A figure with one fixed axes (no layout engine: it would redo the layout per frame)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=dpi)
    FigureCanvasAgg(fig)
    return fig, fig.add_axes(AXES)


class _Frames:
    """Blitting: the static parts (axes, ticks, colour bar) are drawn once per phase; each
    frame restores them and draws only the moving artists, then keeps the RGB image."""

    def __init__(self, fig, moving):
        self.fig, self.moving, self.images = fig, moving, []
        for a in moving:
            a.set_animated(True)

    def background(self):
        self.fig.canvas.draw()
        self.bg = self.fig.canvas.copy_from_bbox(self.fig.bbox)

    def grab(self):
        from PIL import Image

        canvas = self.fig.canvas
        canvas.restore_region(self.bg)
        for a in self.moving:
            a.axes.draw_artist(a)
        rgb = np.asarray(canvas.buffer_rgba())[:, :, :3]
        self.images.append(Image.fromarray(rgb.copy()))

    def save(self, path, fps):
        first, *rest = self.images
        first.save(path, save_all=True, append_images=rest, duration=int(round(1000 / fps)), loop=0)


def _speed_scatter(fig, ax, vmax):
    """The particles' scatter, coloured by speed, and its colour bar (labelled, inside the
    frame: COLORBAR leaves room for the label)."""
    sc = ax.scatter(
        np.zeros(0), np.zeros(0), c=np.zeros(0), cmap="viridis", vmin=0, vmax=vmax, linewidths=0
    )
    cax = fig.add_axes(COLORBAR)
    fig.colorbar(sc, cax=cax, label="speed (m/s)")
    return sc, cax


def _write(path, snaps, limits, flight, n_fly, size, dpi, fps, max_points, title=""):
    fig, ax = _canvas(size, dpi)
    keep = [_keep(s, max_points) for s in snaps]
    speeds = np.concatenate(
        [np.linalg.norm(s["v"][k], axis=1) for s, k in zip(snaps, keep, strict=True)]
    )
    vmax = max(float(np.nanpercentile(speeds, 99)), 1e-9) if speeds.size else 1.0
    width = limits[1][0] - limits[0][0]
    _axes(ax, limits)
    sc, cax = _speed_scatter(fig, ax, vmax)
    head = f"{title}: " if title else ""
    title = ax.set_title("", fontsize=9)
    frames = _Frames(fig, [sc, title])
    frames.background()
    for s, k in zip(snaps, keep, strict=True):
        # a subset draws each particle larger so that the rock still looks continuous
        h = particle_spacing(s, width / 300)[k] * np.sqrt(k.size / max(np.count_nonzero(k), 1))
        sc.set_sizes(marker_area(ax, frames.fig, h, width, frames.fig.dpi))
        sc.set_offsets(np.asarray(s["x"], float)[k])
        sc.set_array(np.linalg.norm(s["v"][k], axis=1))
        title.set_text(f"{head}t = {1e3 * s['time']:.1f} ms")
        frames.grab()
    if n_fly:
        cax.set_visible(False)  # the flight frames show no speed colours
        _flight_frames(frames, ax, sc, title, snaps[-1], keep[-1], flight, n_fly, limits, head)
    frames.save(path, fps)
    return Path(path)


def _flight_frames(frames, ax, sc, title, last, keep, flight, n_fly, limits, head=""):
    """The standing rock (slow at hand-off) in grey, the flown fragments in red, over the
    sky and the ground filled to the frame's edges: the axes take the whole frame (the
    colour bar's place too, and the data limits, not the box, follow the equal aspect), so
    no part of the frame is left undrawn."""
    from rockblast.report.figures import ground_line

    rest = keep & (np.linalg.norm(last["v"], axis=1) < STANDING_SPEED)
    tmax = float(np.nanmax(flight["time_of_flight"]))
    times = np.linspace(0.0, tmax, n_fly + 1)[1:]
    pos = flight_positions(flight, times)
    lo = np.minimum(limits[0], np.nanmin(pos, axis=(0, 1)))
    hi = np.maximum(limits[1], np.nanmax(pos, axis=(0, 1)))
    ax.set_position(FLIGHT_AXES)
    lo, hi = _fill_box(frames.fig, FLIGHT_AXES, lo, hi)
    _axes(ax, (lo, hi))
    ax.set_autoscale_on(False)  # the artists below must not move the limits
    ax.set_facecolor(SKY)
    sc.set_visible(False)
    xr = np.asarray(last["x"], float)[rest]
    ax.scatter(xr[:, 0], xr[:, 1], color="0.55", s=0.5, linewidths=0)
    g = flight.get("ground")
    if g is not None:
        # wider than any limits the equal aspect may give, the ground filled down to them
        big = 10.0 * float(np.max(hi - lo))
        gl = ground_line(g, (lo[0] - big, hi[0] + big), points=2000)
        ax.fill_between(gl[:, 0], lo[1] - big, gl[:, 1], color=ROCK, lw=0, zorder=0.5)
        ax.plot(gl[:, 0], gl[:, 1], color="0.3", lw=1)
    dots = ax.scatter(pos[:, 0, 0], pos[:, 0, 1], color="C3", s=9, linewidths=0)
    frames.moving = [dots, title]
    dots.set_animated(True)
    frames.background()
    t0 = float(flight.get("t_handoff", last["time"]))
    for j, t in enumerate(times):
        dots.set_offsets(pos[:, j])
        title.set_text(f"{head}t = {t0 + t:.2f} s (ballistic flight)")
        frames.grab()


def _fill_box(fig, rect, lo, hi):
    """Limits around [lo, hi] grown along one axis so that, at equal aspect, the data fill
    the whole axes rectangle ``rect`` (figure fractions): nothing of it is left blank."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    box = fig.get_figheight() * rect[3] / (fig.get_figwidth() * rect[2])
    span, mid = hi - lo, 0.5 * (hi + lo)
    want = np.array([max(span[0], span[1] / box), max(span[1], span[0] * box)])
    return mid - 0.5 * want, mid + 0.5 * want


def _axes(ax, limits, adjustable="box"):
    from rockblast.report.figures import VERTICAL

    lo, hi = limits
    pad = 0.02 * (hi - lo)
    ax.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
    ax.set_ylim(lo[1] - pad[1], hi[1] + pad[1])
    ax.set_aspect("equal", adjustable=adjustable)
    ax.set_xlabel("x (m)")
    ax.set_ylabel(VERTICAL)


def animate(
    snapshots_path,
    path,
    *,
    flight=None,
    max_frames=MAX_FRAMES,
    max_points=20_000,
    fps=12,
    size=(6.4, 3.6),
    dpi=80,
    max_bytes=MAX_BYTES,
    title="",
) -> Path:
    """Write the GIF ``path`` from ``snapshots.h5`` (and the ``flight`` dict of
    :func:`rockblast.report.data.load_flight`); ``title`` heads every frame (e.g. the case
    and preset). Returns the path."""
    infos = list_snapshots(snapshots_path)
    if not infos:
        raise ValueError(f"{snapshots_path}: no snapshots to animate")
    for _ in range(4):
        idx, n_fly = _frames(len(infos), flight, max_frames)
        snaps = [read_snapshot(snapshots_path, infos[i].index) for i in idx]
        for s in snaps:
            s["x"], s["v"] = np.asarray(s["x"])[:, :2], np.asarray(s["v"])[:, :2]
        x = np.concatenate([s["x"] for s in snaps])
        limits = (np.nanmin(x, axis=0), np.nanmax(x, axis=0))
        out = _write(path, snaps, limits, flight, n_fly, size, dpi, fps, max_points, title)
        if out.stat().st_size <= max_bytes:
            return out
        max_frames, dpi = max(8, int(max_frames * 0.6)), max(40, int(dpi * 0.75))
    return out
