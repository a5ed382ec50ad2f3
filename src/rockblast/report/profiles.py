"""Face profiles over time: the outermost rock at each height, one line per snapshot."""

from __future__ import annotations

import numpy as np

from rockblast.report.canvas import VERTICAL, _save, new_figure


def plot_face_profiles(history: dict, path=None, bench_height=None, title=None):
    """Distance of the face (m, along the throw direction) against height, one curve per
    time of ``history`` (:func:`rockblast.analysis.face.face_profile_history`)."""
    t = np.asarray(history["time_s"], float)
    z = np.asarray(history["height_m"], float)
    front = np.asarray(history["front_m"], float)
    fig, ax = new_figure((5.6, 4.6))
    ax = ax[0, 0]
    for k in range(t.size):
        ax.plot(front[k], z, "-", lw=1.2, label=f"{t[k] * 1e3:.0f} ms")
    if bench_height is not None:
        ax.axhline(bench_height, color="0.5", lw=0.6, ls=":")
    ax.set_xlabel("face position x (m)")
    ax.set_ylabel(VERTICAL)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, title="time")
    ax.set_title(title or "Face profiles over time")
    return _save(fig, path)
