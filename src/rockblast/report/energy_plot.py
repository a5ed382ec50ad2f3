"""The energy balance of a run over time (``energy.csv``, docs/output.md § Energy).

One panel: the energy put in (explosive work of the borehole loads, the chemical energy of
explicit charges, external work), where it is (kinetic, internal, the change of potential
energy, FEM hourglass), what left through the transmitting boundaries, and the balance
error; the plastic and artificial-viscosity shares of the internal energy dashed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rockblast.analysis.energy import reference_energy
from rockblast.io.results import RunResults

DPI = 120

# (column, label, style); potential is drawn as its change since the start
CURVES = (
    ("input_J", "input (explosive work + chemical)", {"color": "k", "lw": 2.0}),
    ("kinetic_J", "kinetic", {"color": "tab:blue"}),
    ("internal_J", "internal", {"color": "tab:red"}),
    ("plastic_J", "of which plastic", {"color": "tab:red", "ls": "--"}),
    (
        "artificial_J",
        "of which artificial viscosity and stress",
        {"color": "tab:orange", "ls": "--"},
    ),
    ("potential_J", "potential (change)", {"color": "tab:green"}),
    ("hourglass_J", "hourglass (FEM)", {"color": "tab:brown"}),
    ("boundary_J", "left through the boundaries", {"color": "tab:purple"}),
    ("contact_J", "held and dissipated by the contact", {"color": "tab:olive"}),
    ("error_J", "balance error", {"color": "tab:gray", "ls": ":"}),
)


def _figure():
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.4), layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots()


def plot_energy(table, path=None, dimension: int = 2, title: str | None = None):
    """Draw the balance of ``table`` ({column: array}, e.g. ``open_run(f).energy``)."""
    t_ms = np.asarray(table["time_s"], float) * 1e3
    peak = max(
        float(np.max(np.abs(np.asarray(table[c], float)))) for c, _, _ in CURVES if c in table
    )
    scale, prefix = (1e6, "MJ") if peak >= 1e6 else (1e3, "kJ") if peak >= 1e3 else (1.0, "J")
    unit = f"{prefix}/m" if dimension == 2 else prefix
    fig, ax = _figure()
    for col, label, style in CURVES:
        if col not in table:
            continue  # a run recorded before the column existed
        y = np.asarray(table[col], float)
        if col == "potential_J":
            y = y - y[0]
        if col in ("hourglass_J", "plastic_J", "potential_J", "contact_J") and not np.any(y):
            continue  # a term this run does not have
        ax.plot(t_ms, y / scale, label=label, **style)
    ax.set_xlabel("time (ms)")
    ax.set_ylabel(f"energy ({unit})")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    ref = reference_energy(table)
    err = float(np.asarray(table["error_J"], float)[-1])
    closure = f"balance error at the end {err / ref:+.2%} of E_ref (docs/output.md)" if ref else ""
    ax.set_title("\n".join(s for s in (title or "Energy balance", closure) if s), fontsize=10)
    if path is not None:
        fig.savefig(path, dpi=DPI)
    return fig


def plot_energy_file(folder, path, title: str | None = None):
    """The figure of a run folder's ``energy.csv``; False when the run has none."""
    run = RunResults(Path(folder))
    table = run.energy
    if table is None or len(table["time_s"]) < 2:
        return False
    dim = run.snapshots[0].dim if run.snapshots else 2
    plot_energy(table, path, dimension=dim, title=title)
    return True
