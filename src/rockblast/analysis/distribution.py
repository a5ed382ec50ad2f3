"""Fragment size distribution: mass passing versus size, Rosin–Rammler and Swebrec fits,
and a figure with the Kuz-Ram prediction of the same design.

The distribution functions themselves come from :mod:`rockblast.empirical.fragmentation`
(Cunningham 1983/87 Rosin–Rammler with x50 and n; Ouchterlony 2005 Swebrec with x50,
x_max and b). Fits are least squares on the passing curve (scipy.optimize.least_squares).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from rockblast.empirical.fragmentation import (
    LN2,
    rosin_rammler_passing,
    swebrec_b,
    swebrec_passing,
)
from rockblast.errors import InputError


def _sizes(sizes, masses):
    x = np.asarray(sizes, float).ravel()
    m = np.ones_like(x) if masses is None else np.broadcast_to(np.asarray(masses, float), x.shape)
    ok = np.isfinite(x) & (x > 0) & (m > 0)
    if np.count_nonzero(ok) < 2:
        raise InputError("sizes", x.size, "need at least two fragments of positive size")
    return x[ok], m[ok]


def passing_curve(sizes, masses=None, position="upper"):
    """Mass fraction passing P(x) at each distinct fragment size x (sorted).

    "upper": P(x) = Σ_{x_i ≤ x} m_i / Σ m_i (the curve a sieve analysis gives);
    "mid": the middle of each step, (P(x⁻) + P(x))/2 — the mass-weighted Hazen plotting
    position, an unbiased target for fitting a continuous distribution to a sample.
    Returns (x, P)."""
    x, m = _sizes(sizes, masses)
    xs, inv = np.unique(x, return_inverse=True)
    upper = np.cumsum(np.bincount(inv, weights=m)) / m.sum()
    if position == "upper":
        return xs, upper
    if position == "mid":
        return xs, 0.5 * (upper + np.concatenate([[0.0], upper[:-1]]))
    raise InputError("position", position, "use 'upper' or 'mid'")


@dataclass(frozen=True)
class DistributionFit:
    """A fitted passing curve. ``params``: rosin_rammler {x50, n, xc}; swebrec {x50, xmax,
    b}. Quality on the passing fraction: ``rmse``, ``max_error``, ``r2``."""

    model: str
    params: dict
    rmse: float
    max_error: float
    r2: float
    n_points: int

    def passing(self, x) -> np.ndarray:
        p = self.params
        if self.model == "rosin_rammler":
            return rosin_rammler_passing(x, p["x50"], p["n"])
        return swebrec_passing(x, p["x50"], p["xmax"], p["b"])


def _quality(model, params, x, p, residual):
    r = residual
    tot = np.sum((p - p.mean()) ** 2)
    return DistributionFit(
        model,
        params,
        float(np.sqrt(np.mean(r**2))),
        float(np.max(np.abs(r))),
        float(1 - np.sum(r**2) / tot),
        x.size,
    )


def _target(sizes, masses, min_size):
    """Mid-step passing curve at the sizes ≥ ``min_size``: the finer mass still counts in
    P, but sizes below the resolution of the model (a few particle spacings; one-particle
    fines all share one size) are not fitted."""
    x, p = passing_curve(sizes, masses, "mid")
    keep = x >= min_size
    if np.count_nonzero(keep) < 3:
        raise InputError("min_size", min_size, "leaves fewer than three sizes to fit")
    return x[keep], p[keep]


def fit_rosin_rammler(sizes, masses=None, min_size=0.0) -> DistributionFit:
    """Least-squares Rosin–Rammler P = 1 − exp(−ln2 (x/x50)^n) on the mid-step passing
    curve; start from the straight line ln(−ln(1 − P)) = n ln x − n ln x_c (Weibull plot).
    Also reports the characteristic size x_c = x50/(ln 2)^(1/n)."""
    x, p = _target(sizes, masses, min_size)
    sel = (p > 0.02) & (p < 0.98)
    sel = sel if np.count_nonzero(sel) >= 2 else np.ones_like(sel)
    n0, c0 = np.polyfit(np.log(x[sel]), np.log(-np.log1p(-np.clip(p[sel], 1e-9, 1 - 1e-9))), 1)
    n0 = max(n0, 0.05)
    lx50 = (math.log(LN2) - c0) / n0
    fun = lambda q: rosin_rammler_passing(x, math.exp(q[0]), math.exp(q[1])) - p
    res = least_squares(fun, [lx50, math.log(n0)], x_scale="jac", xtol=1e-12, ftol=1e-12)
    x50, n = math.exp(res.x[0]), math.exp(res.x[1])
    return _quality(
        "rosin_rammler", {"x50": x50, "n": n, "xc": x50 / LN2 ** (1 / n)}, x, p, res.fun
    )


def fit_swebrec(sizes, masses=None, min_size=0.0) -> DistributionFit:
    """Least-squares Swebrec P = 1/(1 + [ln(x_max/x)/ln(x_max/x50)]^b) on the mid-step
    passing curve, with x_max ≥ the largest fragment (P = 1 there) and x50 below it; start
    from the Rosin–Rammler fit, x_max = 1.1 × largest and b = 2 ln2 ln(x_max/x50) n
    (Ouchterlony 2005)."""
    x, p = _target(sizes, masses, min_size)
    rr = fit_rosin_rammler(sizes, masses, min_size).params
    top = float(x.max())
    x50_0 = min(rr["x50"], 0.9 * top)
    q0 = [math.log(x50_0), math.log(1.1 * top), math.log(swebrec_b(x50_0, 1.1 * top, rr["n"]))]
    lo = [math.log(x.min()) - 5, math.log(top), -5.0]
    hi = [math.log(top) - 1e-9, math.log(top) + 10, 5.0]
    fun = lambda q: swebrec_passing(x, *np.exp(q)) - p
    res = least_squares(fun, q0, bounds=(lo, hi), x_scale="jac", xtol=1e-12, ftol=1e-12)
    x50, xmax, b = np.exp(res.x)
    return _quality(
        "swebrec", {"x50": float(x50), "xmax": float(xmax), "b": float(b)}, x, p, res.fun
    )


#: Passing fractions reported as P20, P50, P80.
PASSING = (0.2, 0.5, 0.8)


def passing_sizes(sizes, masses=None, fractions=PASSING) -> np.ndarray:
    """Sizes at which the mass passing reaches ``fractions``: the mid-step passing curve
    (:func:`passing_curve`, "mid") interpolated linearly in log size, clamped to the
    smallest and largest fragment. For N equal masses at the quantiles x_i = F⁻¹((i − ½)/N)
    of a distribution F the mid-step curve is exactly F at each x_i, so P_q → F⁻¹(q)."""
    x, p = passing_curve(sizes, masses, "mid")
    return np.exp(np.interp(np.asarray(fractions, float), p, np.log(x)))


def resolved(sizes, masses, min_size) -> bool:
    """Whether at least half of the mass lies in fragments of ``min_size`` or more: a fit
    above ``min_size`` then describes the bulk of the rock, not only its coarse tail."""
    x, m = np.asarray(sizes, float), np.asarray(masses, float)
    return bool(m[x >= min_size].sum() >= 0.5 * m.sum()) if m.sum() > 0 else False


def broken_rock(sizes, masses, in_situ, min_size=0.0) -> dict:
    """P20/P50/P80 (m) and uniformity of the broken rock: the fragments not ``in_situ``
    (bool per fragment, :func:`rockblast.analysis.fragments.in_situ`), with the
    Rosin–Rammler n and Swebrec b fitted above ``min_size``; in-situ mass and its largest
    block alongside. Fits that cannot be made (too few sizes, or most of the mass finer
    than ``min_size``: :func:`resolved`) are None."""
    x = np.asarray(sizes, float)
    m = np.asarray(masses, float)
    keep = ~np.asarray(in_situ, bool)
    total = float(m.sum())
    out = {
        "fragments": int(np.count_nonzero(keep)),
        "mass": float(m[keep].sum()),
        "mass_fraction": float(m[keep].sum() / total) if total > 0 else 0.0,
        "in_situ": {
            "fragments": int(np.count_nonzero(~keep)),
            "mass": float(m[~keep].sum()),
            "largest_m": float(x[~keep].max()) if np.any(~keep) else None,
        },
    }
    for q in PASSING:
        out[f"p{round(100 * q)}_m"] = None
    out["rosin_rammler"] = out["swebrec"] = None
    if np.count_nonzero(keep & (x > 0)) < 2:
        return out
    for q, v in zip(PASSING, passing_sizes(x[keep], m[keep]), strict=True):
        out[f"p{round(100 * q)}_m"] = float(v)
    if not resolved(x[keep], m[keep], min_size):
        out["fit_note"] = (
            f"not fitted: less than half of the broken mass is coarser than {min_size:.3g} m "
            "(a few particles): the sizes are set by the resolution"
        )
        return out
    for key, fit in (("rosin_rammler", fit_rosin_rammler), ("swebrec", fit_swebrec)):
        try:
            f = fit(x[keep], m[keep], min_size)
        except (InputError, ValueError):
            continue
        out[key] = {k: float(v) for k, v in f.params.items()} | {"rmse": f.rmse}
    return out


def _cm(params: dict) -> str:
    """Fit parameters for a legend, sizes in cm (the plot's one unit)."""
    return ", ".join(
        f"{k} {v:.3g}" if k in ("n", "b") else f"{k} {100 * v:.3g} cm"
        for k, v in params.items()
        if k in ("x50", "xmax", "n", "b")
    )


def plot_distribution(
    sizes, masses=None, path=None, fits=(), kuz_ram=None, title=None, in_situ=None
):
    """Figure (matplotlib, Agg canvas; saved as PNG when ``path`` is given) of the simulated
    passing curve of the broken rock, its P20/P50/P80 (markers), the given fits and the
    Kuz-Ram prediction of the same design: ``kuz_ram = {"x50": .., "n": ..}`` (m; the
    summary's ``kuz_ram``), with ``"xmax"`` the Kuz-Ram-linked Swebrec curve (b from
    :func:`swebrec_b`). ``in_situ``: bool per fragment, those left out of the curve (the
    unbroken rock mass; its share is in the legend). Sizes in m, plotted in cm throughout."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    m_all = _sizes(sizes, masses)[1]
    keep = np.ones(np.size(sizes), bool) if in_situ is None else ~np.asarray(in_situ, bool)
    x_k = np.asarray(sizes, float).ravel()[keep]
    m_k = None if masses is None else np.broadcast_to(masses, np.shape(sizes)).ravel()[keep]
    x, p = passing_curve(x_k, m_k)
    fig = Figure(figsize=(6.4, 4.4), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    share = "" if in_situ is None else f", {100 * (1 - _mass(m_k, x_k) / m_all.sum()):.0f} % "
    label = "simulation" + (
        f" (broken rock; in-situ rock{share}of the mass left out)" if share else ""
    )
    ax.step(100 * x, 100 * p, where="post", color="k", lw=1.5, label=label)
    pq = passing_sizes(x_k, m_k)
    ax.plot(
        100 * pq,
        [100 * q for q in PASSING],
        "o",
        color="k",
        mfc="w",
        ms=6,
        label="P20/P50/P80 " + " / ".join(f"{100 * v:.3g}" for v in pq) + " cm",
    )
    # skip a long fine tail; a little room beyond the largest fragment shows its step to 100 %
    lo, hi = x[min(np.searchsorted(p, 0.005), x.size - 1)], 1.3 * x.max()
    if kuz_ram is not None:
        lo, hi = min(lo, 0.1 * kuz_ram["x50"]), max(hi, 3 * kuz_ram["x50"])
    grid = np.geomspace(lo, hi, 200)
    for f in fits:
        ax.plot(
            100 * grid,
            100 * f.passing(grid),
            label=f"{f.model.replace('_', '–')} ({_cm(f.params)})",
        )
    if kuz_ram is not None:
        ax.plot(
            100 * grid,
            100 * rosin_rammler_passing(grid, kuz_ram["x50"], kuz_ram["n"]),
            "--",
            label=f"Kuz-Ram ({_cm({k: kuz_ram[k] for k in ('x50', 'n')})})",
        )
        if kuz_ram.get("xmax"):
            b = swebrec_b(kuz_ram["x50"], kuz_ram["xmax"], kuz_ram["n"])
            ax.plot(
                100 * grid,
                100 * swebrec_passing(grid, kuz_ram["x50"], kuz_ram["xmax"], b),
                ":",
                label=f"Kuz-Ram Swebrec (b {b:.3g}, xmax {100 * kuz_ram['xmax']:.3g} cm)",
            )
    ax.set_xscale("log")
    ax.set_xlabel("fragment size (cm)")
    ax.set_ylabel("mass passing (%)")
    if hi > lo:  # a single fragment size leaves matplotlib's automatic range
        ax.set_xlim(100 * lo, 100 * hi)
    ax.set_ylim(0, 100)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")  # a passing curve leaves that corner free
    if title:
        ax.set_title(title)
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def _mass(m, x) -> float:
    return float(np.size(x) if m is None else np.sum(m))


def _youngs_modulus(material) -> float | None:
    """E = 9KG/(3K + G) from the shear modulus of the strength model and the bulk modulus
    (the polynomial EOS's A1, or a ``bulk_modulus``); None when either is unknown."""
    g = getattr(material.strength, "shear_modulus", None)
    k = getattr(material.eos, "A1", None) or getattr(material.strength, "bulk_modulus", None)
    return None if not (g and k) else 9.0 * k * g / (3.0 * k + g)


def kuz_ram_of(design, derived: dict) -> dict | None:
    """Kuz-Ram prediction of a bench design (the summary's ``kuz_ram``), from its derived
    quantities (``rockblast.design.blast_summary``): mean burden, hole diameter, charge
    length and mass over the holes, the spacing and the total powder factor.

    Assumptions (listed in the result): RMD 50 and JF 0 (massive rock; the design's joints
    are not graded); RDI and HF from the rock material (ρ, E = 9KG/(3K+G) or the UCS f_c,
    Cunningham 1987); no drilling deviation; RWS = 100 × the explosive's specific energy
    E0/ρ0 over the library ANFO's. None for a heading or rock without strength data."""
    from rockblast.empirical.fragmentation import kuz_ram_prediction
    from rockblast.materials.library import get_material

    if design.bench.kind != "bench" or not derived.get("burden_mean_m"):
        return None
    lib = tuple(design.materials.library)
    rock = get_material(design.rock.material, lib)
    ucs = getattr(rock.strength, "fc", None) or getattr(rock.strength, "ucs", None)
    youngs = _youngs_modulus(rock)
    explosive = get_material(design.holes[0].explosive_intervals()[0][2], lib)
    anfo = get_material("anfo")
    rws = 100.0 * (explosive.eos.E0 / explosive.density) / (anfo.eos.E0 / anfo.density)
    mean = lambda key: float(np.mean([v for v in derived[key] if v is not None]))
    try:
        out = kuz_ram_prediction(
            burden=mean("burden_mean_m"),
            spacing=float(derived["spacing_m"]),
            hole_diameter=mean("diameter_m"),
            charge_length=mean("charge_length_m"),
            bench_height=float(design.bench.height),
            charge_mass=mean("charge_mass_kg"),
            powder_factor=float(derived["powder_factor_total_kg_m3"]),
            rock_density=float(rock.density),
            ucs=ucs,
            youngs_modulus=youngs,
            rws=rws,
        )
    except (InputError, TypeError, ValueError):  # e.g. no UCS for a stiff rock
        return None
    out["rws"] = float(rws)
    out["assumptions"] = (
        "Cunningham 1987 Kuz-Ram: RMD 50, JF 0 (massive rock), no drill deviation, "
        "RWS from the specific energy relative to ANFO, means over the holes; Swebrec "
        "x_max = min(S, B) (Ouchterlony 2005); sieve sizes, while the simulated sizes are "
        "equivalent diameters"
    )
    return out
