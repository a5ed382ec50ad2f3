"""Crushed zone, radial cracks and stress attenuation around a single blasthole.

Plain arrays in, numbers out (positions (N, 2) about the hole axis at the origin, damage
(N,), stresses from probe histories), so the functions serve any solver.

Definitions used in rockblast (docs/rht.md, "Confined cylindrical charge"):

* crushed-zone radius r_c: rings of width ``dr`` from the hole wall outwards; in each, the
  fraction of rock particles with damage ≥ ``threshold`` (0.9: residual strength reached);
  r_c is where that fraction first drops below ``coverage`` (0.5: "most of the ring",
  i.e. the ring's median damage is ≥ 0.9), linearly interpolated between ring centres.
* radial cracks: connected clusters of damaged particles (D ≥ 0.5, neighbours within 1.5
  spacings) in an annulus beyond r_c that span it radially, counted where they cross a
  circle in the annulus (:func:`radial_cracks`); the cracked angular fraction of that
  circle is well below 1 for "a few narrow cracks".
* peak radial stress: the largest compression −σ_rr of each probe over time, the probe
  value being the median over the particles of its ring.

Empirical crushed-zone estimates are collected here beside the attenuation law: see
:func:`crushed_radius_attenuation`, :func:`crushed_radius_kanchibotla`,
:func:`crushed_radius_esen`.
"""

from __future__ import annotations

import numpy as np


def polar(x, centre=(0.0, 0.0)):
    """(r, θ) of points x (N, 2) about ``centre``; θ in degrees in (−180, 180]."""
    d = np.asarray(x, float) - np.asarray(centre, float)
    return np.hypot(d[:, 0], d[:, 1]), np.degrees(np.arctan2(d[:, 1], d[:, 0]))


def ring_coverage(r, damage, r0, r1, dr, threshold=0.9):
    """Ring centres and, per ring [r0 + k dr, r0 + (k+1) dr), the fraction of points with
    damage ≥ threshold (NaN for empty rings)."""
    edges = np.arange(r0, r1 + 0.5 * dr, dr)
    k = np.digitize(r, edges) - 1
    nb = edges.size - 1
    ok = (k >= 0) & (k < nb)
    n = np.bincount(k[ok], minlength=nb).astype(float)
    hit = np.bincount(k[ok], weights=(damage[ok] >= threshold).astype(float), minlength=nb)
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = np.where(n > 0, hit / n, np.nan)
    return 0.5 * (edges[:-1] + edges[1:]), frac


def crushed_radius(x, damage, hole_radius, dr, threshold=0.9, coverage=0.5, r_max=None):
    """Crushed-zone radius r_c (m) by the ring-coverage criterion of the module docstring.

    Returns ``hole_radius`` when the first ring is already below ``coverage`` (no crushed
    zone) and the outer edge searched when no ring falls below it."""
    r, _ = polar(x)
    damage = np.asarray(damage, float)
    r_max = r.max() if r_max is None else r_max
    rc, frac = ring_coverage(r, damage, hole_radius, r_max, dr, threshold)
    good = ~np.isnan(frac)
    rc, frac = rc[good], frac[good]
    below = np.nonzero(frac < coverage)[0]
    if below.size == 0:
        return float(r_max)
    i = int(below[0])
    if i == 0:
        return float(hole_radius)
    f0, f1 = frac[i - 1], frac[i]
    return float(rc[i - 1] + (f0 - coverage) / (f0 - f1) * (rc[i] - rc[i - 1]))


def angular_profile(x, damage, r_in, r_out, bins, span=(0.0, 90.0), stat="max"):
    """Bin centres (deg) and the max (or mean) damage per angular bin of the annulus
    r_in ≤ r < r_out (0 for empty bins)."""
    r, th = polar(x)
    sel = (r >= r_in) & (r < r_out) & (th >= span[0]) & (th <= span[1])
    edges = np.linspace(span[0], span[1], bins + 1)
    k = np.clip(np.digitize(th[sel], edges) - 1, 0, bins - 1)
    dmg = np.asarray(damage, float)[sel]
    if stat == "max":
        prof = np.zeros(bins)
        np.maximum.at(prof, k, dmg)
    else:
        n = np.bincount(k, minlength=bins).astype(float)
        s = np.bincount(k, weights=dmg, minlength=bins)
        prof = np.divide(s, n, out=np.zeros(bins), where=n > 0)
    return 0.5 * (edges[:-1] + edges[1:]), prof


def count_runs(mask) -> int:
    """Number of runs of consecutive True values in a 1D boolean array (not wrapped: in a
    quarter model the ends are symmetry planes, a crack on one counts once)."""
    m = np.asarray(mask, bool).astype(np.int8)
    return int(np.count_nonzero(np.diff(np.concatenate([[0], m])) == 1))


def damaged_clusters(x, damage, spacing, threshold=0.5, link=1.5):
    """Connected clusters of damaged points: points with damage ≥ ``threshold`` closer than
    ``link``·spacing are joined (1.5 links the lattice's side and diagonal neighbours);
    the clusters are the connected components of that graph (what a union–find gives).
    Returns labels (N,), −1 for undamaged points."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    hit = np.nonzero(np.asarray(damage, float) >= threshold)[0]
    labels = np.full(len(x), -1, dtype=np.int64)
    if hit.size == 0:
        return labels
    pairs = cKDTree(np.asarray(x, float)[hit]).query_pairs(link * spacing, output_type="ndarray")
    graph = coo_matrix(
        (np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(hit.size, hit.size)
    )
    labels[hit] = connected_components(graph, directed=False)[1]
    return labels


def radial_cracks(
    x, damage, r_in, r_out, spacing, radius=None, threshold=0.5, link=1.5, span=(0.0, 90.0)
):
    """Cracks that run outwards through the annulus r_in ≤ r ≤ r_out.

    The damaged points (D ≥ ``threshold``) of the annulus are grouped into connected
    clusters (:func:`damaged_clusters`); a cluster is a crack only if it spans the annulus
    radially, its innermost point within one spacing of r_in and its outermost within one
    spacing of r_out, so isolated damaged points and tangential (chord-like) damage do not
    count. Cracks are counted where they cross the circle r = ``radius`` (default the
    annulus' middle): a ring ±spacing wide cut into bins one spacing of arc long; each run
    of bins holding a point of a spanning cluster is one crack (two rays joined near r_in
    count two). Returns {"count", "crack_fraction" (bins crossed by cracks / bins),
    "damaged_fraction" (bins with any D ≥ threshold / bins), "angles_deg"}."""
    x = np.asarray(x, float)
    damage = np.asarray(damage, float)
    radius = 0.5 * (r_in + r_out) if radius is None else radius
    r, th = polar(x)
    inside = (r >= r_in) & (r <= r_out) & (th >= span[0]) & (th <= span[1])
    lab = np.full(len(x), -1, dtype=np.int64)
    lab[inside] = damaged_clusters(x[inside], damage[inside], spacing, threshold, link)
    spanning = np.zeros(len(x), dtype=bool)
    for c in np.unique(lab[lab >= 0]):
        rr = r[lab == c]
        if rr.min() <= r_in + spacing and rr.max() >= r_out - spacing:
            spanning |= lab == c
    bins = max(4, int(round(np.radians(span[1] - span[0]) * radius / spacing)))
    centres, crack = angular_profile(
        x, spanning.astype(float), radius - spacing, radius + spacing, bins, span, stat="max"
    )
    _, prof = angular_profile(x, damage, radius - spacing, radius + spacing, bins, span)
    on = crack > 0.5
    runs = np.split(np.arange(bins), np.nonzero(np.diff(on.astype(np.int8)))[0] + 1)
    angles = [float(centres[g].mean()) for g in runs if on[g[0]]]
    return {
        "count": count_runs(on),
        "crack_fraction": float(on.mean()),
        "damaged_fraction": float((prof >= threshold).mean()),
        "angles_deg": angles,
    }


def crack_extent(x, damage, threshold=0.5, quantile=0.99):
    """Reach of the damage (m): the ``quantile`` of the radii of points with damage ≥
    threshold (the quantile keeps a stray damaged particle from setting it)."""
    r, _ = polar(x)
    hit = r[np.asarray(damage, float) >= threshold]
    return float(np.quantile(hit, quantile)) if hit.size else 0.0


def peak_compression(history):
    """Peak radial compression of a probe: max over time of −σ_rr (tension-positive σ_rr,
    history (T, n_particles)), median over the probe's particles."""
    return float(np.median(np.max(-np.asarray(history, float), axis=0)))


def fit_power_law(r, s):
    """Least-squares fit of log s = log P − α log r: returns (P, α). With r in units of the
    hole radius, P is the fitted wall value of σr = P (r/a)^(−α) (Cui et al. 2023)."""
    A = np.stack([np.ones(len(r)), -np.log(np.asarray(r, float))], axis=1)
    coef, *_ = np.linalg.lstsq(A, np.log(np.asarray(s, float)), rcond=None)
    return float(np.exp(coef[0])), float(coef[1])


def crushed_radius_attenuation(hole_radius, wall_pressure, strength, alpha):
    """r_c = a (P/σ_c)^(1/α): the radius where the dynamic attenuation law σr = P (r/a)^(−α)
    (Cui, Liu, Xie & Qian 2023, published-cases.md §4; empirical.stresses) falls to the rock's
    compressive strength σ_c. A simplification of the textbook criterion, which compares the
    equivalent stress (≈ 1.1 σr for μd ≈ 0.2) with the *dynamic* compressive strength (a
    DIF of 1.5–3 or more at blast rates would shrink r_c by DIF^(1/α)); recalled, not
    checked against a primary text."""
    return hole_radius * (wall_pressure / strength) ** (1.0 / alpha)


def crushed_radius_kanchibotla(hole_radius, borehole_pressure, ucs):
    """r_c = r0 √(P_b/σc) (Kanchibotla, Valery & Morrell 1999, Explo '99, Kalgoorlie, the
    JKMRC crush-zone model; listed in Ouchterlony 2003 and Shadabfar et al. 2021, Energies
    14:29): crushing where the borehole pressure, decaying as the static Lamé (r0/r)²,
    exceeds the UCS. The √ form is recalled, not checked against the primary text. It is the
    attenuation-law construction with α = 2 (:func:`crushed_radius_attenuation`), so the two
    are not independent estimates."""
    return hole_radius * np.sqrt(borehole_pressure / ucs)


def crushing_zone_index(borehole_pressure, youngs_modulus, poisson, ucs):
    """CZI = P_b³/(K σc²), K = E_d/(1 + ν_d), dimensionless (Esen, Onederra & Bilgin 2003,
    Int. J. Rock Mech. Min. Sci. 40:485). Confirmed from the paper's abstract: CZI is a
    dimensionless function of the borehole pressure, the UCS and the dynamic Young's modulus
    and Poisson's ratio; the cubic form and K are recalled, not checked against the text.
    P_b in the paper comes from the explosive's detonation state (the review of Shadabfar
    et al. 2021 lists ρe and the ideal D_CJ among its inputs), i.e. closer to the nominal
    ρ0D²/8 than to a simulation's own wall pressure."""
    k = youngs_modulus / (1.0 + poisson)
    return borehole_pressure**3 / (k * ucs**2)


def crushed_radius_esen(hole_radius, borehole_pressure, youngs_modulus, poisson, ucs):
    """r_c = 0.812 r0 CZI^0.219 (Esen et al. 2003: back-analysis of the crushed zone
    measured in 92 blasting tests on 1.5 × 1.0 × 1.1 m concrete blocks of low to high
    strength with two commercial explosives; the constants are recalled). r_c = r0 at
    CZI ≈ 2.6: below that the formula predicts no crushing, so for a strong, stiff rock
    under a moderate pressure it is used at the edge of its calibration."""
    czi = crushing_zone_index(borehole_pressure, youngs_modulus, poisson, ucs)
    return 0.812 * hole_radius * czi**0.219
