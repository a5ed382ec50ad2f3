"""Gauges: the point and line monitors of a run as pressure, velocity and stress histories,
and their peak particle velocity (PPV) against scaled distance with the USBM fit.

What it reads: ``monitors/NAME.csv`` of the run loop (``time_s``, ``v_x_m_s``, ``v_y_m_s``
[, ``v_z_m_s``], ``p_Pa`` [, ``stress_xx_Pa`` ... ``stress_zx_Pa``]; docs/output.md); a
line monitor of k points writes ``NAME_0`` … ``NAME_{k-1}``. Face clusters have no pressure
column and are not gauges. Positions come from the design's monitors (a point gauge
follows the particle nearest to its position at the start).

Scaled distance SD = R/√W (USBM; :mod:`rockblast.empirical.vibration`): R the gauge's
shortest distance to an explosive column of a hole fired by the time of its PPV (any hole
when none had), W the largest charge per delay (kg; in a 2D section the charges of the
section's holes, one per row). PPV is the largest particle speed |v| of the record, in mm/s
as the site constants are usually given. A gauge whose particle moved more than MOVED_M
over the record (∫v dt) sits in broken or thrown rock: its peak speed is throw, not
vibration, and it is left out of the fit (still listed).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rockblast.empirical.vibration import DELAY_WINDOW_S, fit_usbm, scaled_distance
from rockblast.io.csv import read_history_csv
from rockblast.io.labels import VOIGT
from rockblast.report.canvas import _save, new_figure

#: The usual Holmberg–Persson constants, PPV = K Q^α R^−β (mm/s, kg, m), for comparison
#: when the site's own are not given (Holmberg & Persson 1979; not site constants).
GENERIC_HP = {"k": 700.0, "alpha": 0.7, "beta": 1.5}
MAX_DRAWN = 12
#: Displacement over the record beyond which a gauge is in moving rock (not fitted).
MOVED_M = 0.05  # gauges drawn in the history figure (evenly chosen beyond this)


def read_gauges(folder) -> dict[str, dict]:
    """Gauge histories of a run folder: name → {"t" (n,), "v" (n, dim), "p" (n,),
    "stress" (n, 6) or None} (SI), from every ``monitors/*.csv`` with a ``p_Pa`` column."""
    out: dict[str, dict] = {}
    folder = Path(folder) / "monitors"
    for path in sorted(folder.glob("*.csv")) if folder.is_dir() else []:
        cols, data = read_history_csv(path)
        if "p_Pa" not in cols or "time_s" not in cols:
            continue
        vel = [cols.index(c) for c in (f"v_{a}_m_s" for a in "xyz") if c in cols]
        sig = [cols.index(c) for c in (f"stress_{v}_Pa" for v in VOIGT) if c in cols]
        out[path.stem] = {
            "t": data[:, cols.index("time_s")],
            "v": data[:, vel],
            "p": data[:, cols.index("p_Pa")],
            "stress": data[:, sig] if len(sig) == 6 else None,
        }
    return out


def gauge_positions(design) -> dict[str, np.ndarray]:
    """Gauge name (as the run names its monitors) → position, for point and line monitors."""
    out = {}
    for m in design.monitors:
        if m.kind == "point":
            out[m.name] = np.asarray(m.position, float)
        elif m.kind == "line":
            pts = np.atleast_2d(m.points())
            for k, p in enumerate(pts):
                out[m.name if len(pts) == 1 else f"{m.name}_{k}"] = np.asarray(p, float)
    return out


def charge_distance(design, point, time=None) -> float:
    """Shortest distance (m) from ``point`` to the explosive columns of the design; with
    ``time`` (s), to those of holes fired by then (all when none was)."""
    p = np.asarray(point, float)
    segs = design.charge_segments()
    if time is not None:
        fired = [(i, g) for i, g in segs if design.holes[i].delay <= time]
        segs = fired or segs
    best = np.inf
    for _, seg in segs:
        a, b = np.asarray(seg.start, float), np.asarray(seg.end, float)
        ab = b - a
        s = float(np.clip(np.dot(p - a, ab) / max(np.dot(ab, ab), 1e-300), 0.0, 1.0))
        best = min(best, float(np.linalg.norm(p - (a + s * ab))))
    return best


def von_mises(stress) -> np.ndarray:
    """Equivalent stress q = √(3 J2) of Voigt rows (xx, yy, zz, xy, yz, zx) (Pa)."""
    s = np.asarray(stress, float)
    xx, yy, zz, xy, yz, zx = s.T
    return np.sqrt(
        0.5 * ((xx - yy) ** 2 + (yy - zz) ** 2 + (zz - xx) ** 2) + 3 * (xy**2 + yz**2 + zx**2)
    )


def ppv_table(gauges: dict, positions: dict, design, charge_per_delay: float) -> list[dict]:
    """One row per gauge with a known position: distance, scaled distance, PPV (mm/s), peak
    pressure (MPa), the time of the PPV (ms), the displacement over the record (m) and
    whether it enters the fit (``fitted``: moved less than MOVED_M)."""
    rows = []
    for name, g in gauges.items():
        if name not in positions or g["t"].size == 0:
            continue
        speed = np.linalg.norm(g["v"], axis=1)
        k = int(np.argmax(speed))
        r = charge_distance(design, positions[name], float(g["t"][k]))
        moved = float(np.linalg.norm(np.trapezoid(g["v"], g["t"], axis=0)))
        rows.append(
            {
                "name": name,
                "distance_m": r,
                "scaled_distance": float(scaled_distance(r, charge_per_delay)),
                "ppv_mm_s": float(1e3 * speed[k]),
                "ppv_time_ms": float(1e3 * g["t"][k]),
                "peak_pressure_mpa": float(1e-6 * np.max(g["p"])),
                "moved_m": moved,
                "fitted": moved < MOVED_M,
            }
        )
    return rows


def fit_table(rows) -> dict | None:
    """USBM fit K (mm/s), β of the rows' PPV against scaled distance; None if it cannot be
    made (fewer than two distinct distances)."""
    from rockblast.errors import InputError

    rows = [r for r in rows if r.get("fitted", True)]
    try:
        return fit_usbm([r["scaled_distance"] for r in rows], [r["ppv_mm_s"] for r in rows])
    except InputError:
        return None


def _exponent(beta: float) -> str:
    """The exponent −β of a fit as text, "−1.6" (or "+0.4" where PPV grew with distance)."""
    return f"{-beta:+.3g}".replace("-", "−")


def _pick(names, n=MAX_DRAWN):
    if len(names) <= n:
        return list(names)
    return [names[int(round(i))] for i in np.linspace(0, len(names) - 1, n)]


def plot_gauge_histories(gauges: dict, path=None, title=None, names=None):
    """Pressure (MPa), particle speed |v| (m/s) and von Mises stress (MPa, when recorded)
    of the gauges against time (ms), one colour per gauge (at most MAX_DRAWN)."""
    names = _pick(sorted(gauges) if names is None else list(names))
    rows = 3 if any(gauges[n]["stress"] is not None for n in names) else 2
    fig, axes = new_figure((7.2, 2.2 * rows + 0.6), rows, 1, sharex=True)
    ax = axes[:, 0]
    for i, n in enumerate(names):
        g, c = gauges[n], f"C{i % 10}"
        t = 1e3 * g["t"]
        ax[0].plot(t, 1e-6 * g["p"], color=c, lw=0.8, label=n)
        ax[1].plot(t, np.linalg.norm(g["v"], axis=1), color=c, lw=0.8)
        if rows == 3 and g["stress"] is not None:
            ax[2].plot(t, 1e-6 * von_mises(g["stress"]), color=c, lw=0.8)
    ax[0].set_ylabel("pressure (MPa)")
    ax[1].set_ylabel("particle speed (m/s)")
    if rows == 3:
        ax[2].set_ylabel("von Mises stress (MPa)")
    ax[-1].set_xlabel("time (ms)")
    for a in ax:
        a.grid(alpha=0.3)
    ax[0].legend(fontsize=6, ncol=3)
    ax[0].set_title(title or "Gauge histories")
    return _save(fig, path)


def plot_ppv(rows, fit=None, path=None, charge_per_delay=None, site=None, title=None):
    """PPV (mm/s) against scaled distance R/√W (m/kg^½), log–log, with the USBM fit of the
    gauges and the site's law ``site`` = {"k", "beta"} (USBM) or {"k", "alpha", "beta"}
    (Holmberg–Persson; drawn for W = ``charge_per_delay``); without ``site`` the generic
    Holmberg–Persson constants (GENERIC_HP), labelled as such."""
    sd = np.array([r["scaled_distance"] for r in rows], float)
    v = np.array([r["ppv_mm_s"] for r in rows], float)
    fit_in = np.array([r.get("fitted", True) for r in rows], bool)
    fig, ax = new_figure()
    ax = ax[0, 0]
    ax.loglog(sd[fit_in], v[fit_in], "o", color="C0", mfc="none", label="gauges (rockblast)")
    if not fit_in.all():
        ax.loglog(
            sd[~fit_in],
            v[~fit_in],
            "x",
            color="0.5",
            label=f"gauges in moving rock (moved > {100 * MOVED_M:g} cm; not fitted)",
        )
    grid = np.geomspace(sd.min() / 1.5, sd.max() * 1.5, 100) if sd.size else np.array([1.0])
    if fit is not None:
        ax.loglog(
            grid,
            fit["k"] * grid ** -fit["beta"],
            "-",
            color="C0",
            label=f"fit PPV = {fit['k']:.4g} SD^{_exponent(fit['beta'])} (R² {fit['r2']:.2f})",
        )
    law, what = (site, "site") if site is not None else (GENERIC_HP, "generic H–P")
    if law is not None and (charge_per_delay or "alpha" not in law):
        if "alpha" in law:  # PPV = K W^α R^−β with R = SD √W
            w = float(charge_per_delay)
            line = law["k"] * w ** law["alpha"] * (grid * np.sqrt(w)) ** -law["beta"]
            text = f"{what}: K {law['k']:g}, α {law['alpha']:g}, β {law['beta']:g}"
        else:
            line = law["k"] * grid ** -law["beta"]
            text = f"{what}: K {law['k']:g}, β {law['beta']:g}"
        ax.loglog(grid, line, "--", color="0.4", label=text)
    ax.set_xlabel("scaled distance R/√W (m/kg^½)")
    ax.set_ylabel("PPV (mm/s)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title(title or "Peak particle velocity versus scaled distance")
    return _save(fig, path)


def report_section(folder, summary, design, want, figure, site, tag) -> list[str]:
    """report.md's gauge section: the PPV table and fit; ``figure`` (markdown's figure
    maker) draws the histories and the PPV plot when ``want`` names them."""

    if design is None or not want & {"gauges", "ppv"}:
        return []
    hist = read_gauges(folder)
    pos = gauge_positions(design)
    hist = {k: v for k, v in hist.items() if k in pos}
    if not hist:
        return []
    w = summary.get("charge_per_delay_kg")
    rows = ppv_table(hist, pos, design, w) if w else []
    fit = fit_table(rows)
    lines = ["## Gauges", ""]
    if rows:
        lines += [
            f"Peak particle velocity of {len(rows)} gauges against the scaled distance "
            f"R/√W, W = {w:.3g} kg the largest charge per {DELAY_WINDOW_S * 1e3:g} ms delay"
            + (" (the section's holes; a real row fires more)" if design.dimension == 2 else "")
            + ", R the distance to the nearest charge fired by the time of the PPV.",
            "",
        ]
        if fit is not None:
            lines += [
                f"USBM fit of the gauges: PPV = {fit['k']:.4g} (R/√W)^{_exponent(fit['beta'])} "
                f"mm/s (R² {fit['r2']:.2f}, {fit['n']} gauges in the rock mass)"
                + (
                    f"; site: K {site['k']:g} mm/s, β {site['beta']:g}."
                    if site
                    else "; no site constants given."
                )
                + (
                    " A 2D section spreads the wave cylindrically (∝ R^−½ before damping): "
                    "its β is not a 3D site's."
                    if design.dimension == 2
                    else ""
                ),
                "",
            ]
        lines += [
            f"Gauges whose particle moved more than {100 * MOVED_M:g} cm sit in broken or "
            "thrown rock (their peak speed is throw, not vibration) and are not fitted.",
            "",
            "| gauge | R m | R/√W m/kg^½ | PPV mm/s | at ms | peak pressure MPa | moved m "
            "| fitted |",
            "|---|---|---|---|---|---|---|---|",
        ]
        lines += [
            f"| {r['name']} | {r['distance_m']:.2f} | {r['scaled_distance']:.3g} | "
            f"{r['ppv_mm_s']:.4g} | {r['ppv_time_ms']:.1f} | {r['peak_pressure_mpa']:.3g} | "
            f"{r['moved_m']:.3f} | {'yes' if r['fitted'] else 'no'} |"
            for r in rows
        ]
        lines.append("")
    figure(
        "gauges",
        "Gauge histories",
        lambda p: plot_gauge_histories(hist, p, title=f"Gauge histories ({tag})") is not None,
    )
    figure(
        "ppv",
        "PPV versus scaled distance",
        lambda p: (
            bool(rows)
            and plot_ppv(rows, fit, p, w, site, title=f"PPV versus scaled distance ({tag})")
            is not None
        ),
    )
    return lines
