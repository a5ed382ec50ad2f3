"""The figures' common canvas: a matplotlib Figure on the Agg canvas (no display, no
global backend change), saved as PNG at DPI, and the one name of the vertical axis."""

from __future__ import annotations

DPI = 120
#: The one name of the vertical axis in every spatial figure (maps, flight, pile, profiles).
VERTICAL = "elevation y (m)"


def new_figure(size=(6.4, 4.4), rows=1, cols=1, **kw):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots(rows, cols, squeeze=False, **kw)


def _save(fig, path):
    if path is not None:
        fig.savefig(path, dpi=DPI)
    return fig
