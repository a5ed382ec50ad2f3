"""The report's fragmentation: the size-distribution figure of the broken rock and the
P20/P50/P80 table next to the design's Kuz-Ram prediction (summary ``fragmentation`` and
``kuz_ram``; analysis.distribution)."""

from __future__ import annotations

import numpy as np


def _fmt(v, spec=".2f", unit=""):
    return "–" if v is None or not np.isfinite(v) else f"{v:{spec}}{unit}"


def distribution_figure(flight, kuz_ram, spacing, path, tag=""):
    """The size-distribution figure of the broken rock (flight.h5's fragments less the
    in-situ ones), with its fits and Kuz-Ram's curves; False without fragment data."""
    from rockblast.analysis.distribution import (
        fit_rosin_rammler,
        fit_swebrec,
        plot_distribution,
        resolved,
    )
    from rockblast.errors import InputError

    if flight is None or "fragment_size" not in flight:
        return False
    x, m = flight["fragment_size"], flight["fragment_mass"]
    unbroken = flight.get("fragment_in_situ")
    keep = np.ones(x.size, bool) if unbroken is None else ~np.asarray(unbroken, bool)
    if np.count_nonzero(x[keep] > 0) < 2:
        return "fewer than two fragments of broken rock"
    fits = []
    # one-particle fines all share one size: fit above two particle spacings, and only
    # where that is most of the broken mass
    for fit in (fit_rosin_rammler, fit_swebrec) if resolved(x[keep], m[keep], 2 * spacing) else ():
        try:
            fits.append(fit(x[keep], m[keep], min_size=2.0 * spacing))
        except InputError:
            pass
    plot_distribution(
        x,
        m,
        path,
        fits=fits,
        kuz_ram=kuz_ram,
        in_situ=unbroken,
        title=f"Fragment size distribution, broken rock ({tag})",
    )
    return True


def fragmentation_lines(summary) -> list[str]:
    """P20/P50/P80 and uniformity of the broken rock next to Kuz-Ram's (cm)."""
    fr, kr = summary.get("fragmentation") or {}, summary.get("kuz_ram") or {}
    if not fr.get("p50_m") and not kr:
        return []
    cm = lambda v: _fmt(None if v is None else 100 * v, ".3g")
    rr, sw = fr.get("rosin_rammler") or {}, fr.get("swebrec") or {}
    lines = [
        "**Fragmentation of the broken rock** (sizes in cm):",
        "",
        "| | P20 | P50 | P80 | uniformity n (Rosin–Rammler) | Swebrec b |",
        "|---|---|---|---|---|---|",
        f"| rockblast, broken rock | {cm(fr.get('p20_m'))} | {cm(fr.get('p50_m'))} | "
        f"{cm(fr.get('p80_m'))} | {_fmt(rr.get('n'), '.3g')} | {_fmt(sw.get('b'), '.3g')} |",
    ]
    if kr:
        lines.append(
            f"| Kuz-Ram (Cunningham 1987) | {cm(kr.get('p20_m'))} | {cm(kr.get('p50_m'))} | "
            f"{cm(kr.get('p80_m'))} | {_fmt(kr.get('n'), '.3g')} | {_fmt(kr.get('b'), '.3g')} |"
        )
    lines.append("")
    ins = fr.get("in_situ") or {}
    if fr.get("in_situ_rule"):
        lines += [
            f"In-situ rock is left out: {fr['in_situ_rule']}. Here "
            f"{ins.get('fragments', 0)} fragment(s), "
            f"{100 * (1 - fr.get('mass_fraction', 1.0)):.0f} % of the rock mass"
            + (f" (largest {ins['largest_m']:.2f} m)" if ins.get("largest_m") is not None else "")
            + "; the broken rock is "
            f"{fr.get('fragments', 0)} fragment(s).",
            "",
        ]
    one = fr.get("single_particle_m")
    if one and fr.get("p50_m") and fr["p50_m"] < 2.0 * one:
        lines += [
            f"⚠ The broken rock's P50 is within 2× the size of one particle "
            f"({100 * one:.3g} cm): the fragments are set by the resolution, not resolved; "
            "a finer preset is needed for a size distribution.",
            "",
        ]
    if fr.get("fit_note"):
        lines += [f"Uniformity of the broken rock {fr['fit_note']}.", ""]
    if kr.get("assumptions"):
        lines += [f"Kuz-Ram: {kr['assumptions']}.", ""]
    elif not kr:
        lines += ["No Kuz-Ram prediction (it is a bench-blasting model; a heading has none).", ""]
    return lines
