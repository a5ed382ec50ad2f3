"""The report of a blasted bonded-particle section (a section design, the DEM): energy
histories and their balance, bond breaks over time, the crack map, the fragments' area
gradation (docs/output.md, "Bonded-particle sections"). Read from summary.json and the run
folder's ``energy.csv``, ``cracks.csv``, ``fragments.csv``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rockblast.io.csv import read_history_csv
from rockblast.report.canvas import DPI, VERTICAL, new_figure

# (column of energy.csv, label, style)
BOOKS = (
    ("expansion_J", "work of the expansion (input)", {"color": "k", "lw": 2.0}),
    ("kinetic_J", "kinetic", {"color": "tab:blue"}),
    ("bond_strain_J", "bond strain", {"color": "tab:red"}),
    ("contact_strain_J", "contact strain", {"color": "tab:orange"}),
    ("friction_J", "friction", {"color": "tab:green"}),
    ("damping_J", "damping", {"color": "tab:olive"}),
    ("bond_break_J", "held by broken bonds", {"color": "tab:brown"}),
    ("boundary_J", "left through the boundary", {"color": "tab:purple"}),
    ("error_J", "balance error", {"color": "tab:gray", "ls": ":"}),
)


def plot_books(energy_csv, path) -> bool:
    cols, rows = read_history_csv(energy_csv)
    if rows.shape[0] < 2:
        return False
    fig, ax = new_figure()
    ax = ax[0, 0]
    t = rows[:, cols.index("time_s")] * 1e3
    for col, label, style in BOOKS:
        v = rows[:, cols.index(col)]
        if col in ("kinetic_J", "bond_strain_J", "contact_strain_J"):
            v = v - v[0]  # the in-situ stores at t = 0 taken off: the change
            label += " (change)"
        ax.plot(t, v, label=label, **style)
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("energy (J per m of thickness)")
    ax.legend(fontsize=7)
    ax.set_title("energy books of the DEM")
    fig.savefig(path, dpi=DPI)
    return True


def plot_breaks(history: dict, path) -> bool:
    t = np.asarray(history.get("time_s", []), float)
    if t.size < 2:
        return False
    fig, ax = new_figure()
    ax = ax[0, 0]
    for kind, c in (("tension", "tab:red"), ("shear", "tab:blue")):
        ax.plot(t * 1e3, history[kind], color=c, label=f"{kind} breaks")
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("broken bonds (cumulative)")
    ax.legend()
    fig.savefig(path, dpi=DPI)
    return True


def plot_cracks(cracks_csv, section: dict, path) -> bool:
    _, rows = read_history_csv(cracks_csv)
    w, h = section["width_m"], section["height_m"]
    fig, ax = new_figure(size=(6.4, 6.4 * h / w + 0.6))
    ax = ax[0, 0]
    ax.plot([0, w, w, 0, 0], [0, 0, h, h, 0], color="k", lw=0.8)
    for lay in section["layers"][:-1]:
        ax.axhline(lay["bottom_m"], color="tab:gray", ls="--", lw=0.8)
    for hole in section["holes"]:
        c = hole["center_m"]
        ax.add_patch(_circle(c, hole["radius_m"]))
        ax.annotate(hole["name"], c, ha="center", va="center", fontsize=7)
    for shear, color, label in ((0.0, "tab:red", "tension"), (1.0, "tab:blue", "shear")):
        sel = rows[rows[:, 1] == shear] if rows.size else rows
        if sel.size:
            from matplotlib.collections import LineCollection

            seg = sel[:, 2:6].reshape(-1, 2, 2)
            ax.add_collection(LineCollection(seg, colors=color, linewidths=0.8, label=label))
    ax.set_xlim(0, w)
    ax.set_ylim(0, h)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel(VERTICAL)
    ax.set_title(f"crack map: {rows.shape[0]} broken bonds (red tension, blue shear)")
    fig.savefig(path, dpi=DPI)
    return True


def _circle(c, r):
    from matplotlib.patches import Circle

    return Circle(c, r, fill=False, color="k", lw=0.8)


def plot_gradation(grad: dict, path) -> bool:
    a = np.asarray(grad.get("area_m2", []), float)
    if a.size < 2:
        return False
    fig, ax = new_figure()
    ax = ax[0, 0]
    ax.semilogx(a, 100.0 * np.asarray(grad["passing"]), "o-")
    ax.set_xlabel("fragment area (m² per m of thickness)")
    ax.set_ylabel("area in fragments no larger (%)")
    ax.set_title("fragment gradation by area (bonded clusters of ≥ 2 discs)")
    fig.savefig(path, dpi=DPI)
    return True


def plot_roses(roses: dict, path, names=()) -> bool:
    """Polar roses of the contact forces (the whole section and each layer, ``names`` the
    layers'), mirrored to the full circle."""
    if not roses or not roses.get("all", {}).get("angle_deg"):
        return False
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    keys = list(roses)
    fig = Figure(figsize=(3.2 * len(keys), 3.4), layout="constrained")
    FigureCanvasAgg(fig)
    for n, key in enumerate(keys):
        ax = fig.add_subplot(1, len(keys), n + 1, projection="polar")
        a = np.radians(np.asarray(roses[key]["angle_deg"]))
        f = np.asarray(roses[key]["force_N"], float)
        width = np.pi / max(len(a), 1)
        ax.bar(np.concatenate([a, a + np.pi]), np.concatenate([f, f]), width=width, alpha=0.7)
        k = int(key[5:]) if key.startswith("layer") and key[5:].isdigit() else None
        label = names[k] if k is not None and k < len(names) and names[k] else key
        ax.set_title(f"contact forces: {label}", fontsize=8)
        ax.set_yticklabels([])
    fig.savefig(path, dpi=DPI)
    return True


def plot_velocity_maps(folder, section: dict, path) -> bool:
    """The discs coloured by speed at mid-run and at the end (snapshots.h5)."""
    from rockblast.io.hdf5 import list_snapshots, read_snapshot

    h5 = Path(folder) / "snapshots.h5"
    infos = list_snapshots(h5) if h5.is_file() else []
    if len(infos) < 2:
        return False
    picks = [infos[len(infos) // 2], infos[-1]]
    fig, axes = new_figure(size=(9.6, 3.6), cols=2)
    w, h = section["width_m"], section["height_m"]
    vmax = 0.0
    snaps = [read_snapshot(h5, info.index) for info in picks]
    for snap in snaps:
        vmax = max(vmax, float(np.hypot(*np.asarray(snap["v"]).T).max()))
    from matplotlib.collections import EllipseCollection

    for ax, info, snap in zip(axes[0], picks, snaps, strict=True):
        x, r = np.asarray(snap["x"]), np.asarray(snap["r"])
        speed = np.hypot(*np.asarray(snap["v"]).T)
        col = EllipseCollection(2 * r, 2 * r, 0.0, units="xy", offsets=x,
                                offset_transform=ax.transData, cmap="viridis")  # fmt: skip
        col.set_array(speed)
        col.set_clim(0.0, vmax or 1.0)
        ax.add_collection(col)
        ax.set_xlim(0, w)
        ax.set_ylim(0, h)
        ax.set_aspect("equal")
        ax.set_title(f"speed at {info.time * 1e3:.3g} ms", fontsize=9)
        ax.set_xlabel("x (m)")
    axes[0][0].set_ylabel(VERTICAL)
    fig.colorbar(col, ax=axes[0].tolist(), label="speed (m/s)")
    fig.savefig(path, dpi=DPI)
    return True


def _fmt(v, spec=".3g"):
    return "—" if v is None else format(v, spec)


def write_section_report(folder, summary: dict, design=None) -> Path:
    """``report.md`` and its figures for a section run (module docstring)."""
    folder = Path(folder)
    name = summary.get("case", "run")
    sec, en = summary["section"], summary.get("energy", {})
    bonds, frag = summary["bonds"], summary["fragments"]
    made, missing = [], []

    def figure(title, fname, make):
        try:
            ok = make(folder / fname)
        except (ValueError, KeyError, OSError) as exc:
            ok = f"could not be drawn ({exc})"
        if ok is True:
            made.append(f"![{title}]({fname})")
        else:
            missing.append(f"{title}: {ok or 'no data in this run'}")

    figure("Energy books", "energy.png", lambda p: plot_books(folder / "energy.csv", p))
    figure("Bond breaks over time", "breaks.png", lambda p: plot_breaks(bonds["history"], p))
    figure("Crack map", "cracks.png", lambda p: plot_cracks(folder / "cracks.csv", sec, p))
    figure("Fragment gradation", "fragments.png", lambda p: plot_gradation(frag["gradation"], p))
    names = [lay["name"] for lay in sec["layers"]]
    figure("Contact-force roses", "roses.png",
           lambda p: plot_roses(summary.get("contact_rose"), p, names))  # fmt: skip
    figure("Velocity maps", "velocity.png", lambda p: plot_velocity_maps(folder, sec, p))
    ref = en.get("reference_J", 0.0)
    lines = [
        f"# rockblast report: {name} (bonded-particle DEM)",
        "",
        f"Preset {summary.get('preset')}: section {sec['width_m']:g} m × {sec['height_m']:g} m "
        f"(scale {sec['scale']:g} of the design), {summary['particles']:,} discs, "
        f"{bonds['initial']:,} bonds, {summary['steps']:,} steps of {summary['dt_s']:.3g} s to "
        f"{summary['end_time_s'] * 1e3:.3g} ms, {summary['wall_s']:.1f} s wall.",
        "",
        "| layer | material | from y (m) | to y (m) | discs | c_p (m/s) | broken bonds |",
        "|---|---|---|---|---|---|---|",
    ]
    for k, lay in enumerate(sec["layers"]):
        nb = bonds["broken_by_layer"][k] if k < len(bonds["broken_by_layer"]) else 0
        lines.append(
            f"| {lay['name']} | {lay['material']} | {lay['bottom_m']:.3g} | {lay['top_m']:.3g} "
            f"| {lay['discs']} | {lay['p_wave_m_s']:.0f} | {nb} |"
        )
    lines += ["", "| hole | centre (m) | delay (ms) | first loading (ms) | peak (Pa) |",
              "|---|---|---|---|---|"]  # fmt: skip
    for hole, first in zip(sec["holes"], summary["holes_first_loading_s"], strict=True):
        c = ", ".join(f"{v:.3g}" for v in hole["center_m"])
        lines.append(
            f"| {hole['name']} | ({c}) | {hole['delay_s'] * 1e3:.3g} | "
            f"{_fmt(None if first is None else first * 1e3)} | {hole['peak_Pa']:.3g} |"
        )
    lines += [
        "",
        "## Energy (J per m of thickness, at the end)",
        "",
        "| expansion work | kinetic | bond strain | contact strain | friction | damping | "
        "broken bonds | boundary | balance error |",
        "|---|---|---|---|---|---|---|---|---|",
        "| " + " | ".join(_fmt(en.get(k)) for k in (
            "expansion_J", "kinetic_J", "bond_strain_J", "contact_strain_J", "friction_J",
            "damping_J", "bond_break_J", "boundary_J", "error_J")) + " |",
        "",
        f"Balance: |error| / work put in = {_fmt(en.get('relative_error'), '.2%')} at the end, "
        f"{_fmt(en.get('max_relative_error'), '.2%')} at worst (work put in {_fmt(ref)} J/m).",
        "",
        "## Bonds and fragments",
        "",
        f"Broken: {bonds['broken_tension']} in tension, {bonds['broken_shear']} in shear "
        f"({bonds['broken_across_layers']} across the layer interface). Fragments (bonded "
        f"clusters of ≥ 2 discs): {frag['count']}, and {frag['single_discs']} loose discs; the "
        f"largest {frag['largest_area_m2']:.3g} m² ({frag['largest_share']:.1%} of the rock, "
        f"{frag['largest_discs']} discs); A50 {_fmt(frag['gradation']['a50_m2'])} m².",
        "",
        "## Figures",
        "",
        *made,
        "",
    ]  # fmt: skip
    if missing:
        lines += ["Not drawn:", "", *[f"- {m}" for m in missing], ""]
    if sec["scale"] != 1.0:
        lines += [
            f"ASSUMED: this preset scales the section's lengths (not the holes' radii) and "
            f"times by {sec['scale']:g} (design/section.py): a quick look, not the design's "
            "answer.",
            "",
        ]
    out = folder / "report.md"
    out.write_text("\n".join(lines))
    return out


__all__ = [
    "plot_books",
    "plot_breaks",
    "plot_cracks",
    "plot_gradation",
    "plot_roses",
    "plot_velocity_maps",
    "write_section_report",
]
