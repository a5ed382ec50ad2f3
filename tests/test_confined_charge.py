"""Confined cylindrical charge (El Aljibe, Kalatongke RHT sets) and the crush.py analysis.

The physics tests run a reduced case (a/6 spacing, 15a quarter model) read at t_read, when
the P wave reaches the dashpots and before any reflection from them is back (the products
never vent, so r_c grows with the reading time: docs/rht.md gives r_c(t)). They check the
bands stated in docs/rht.md ("Confined cylindrical charge"); where a case misses a band it
is a strict xfail whose reason states the gap (the band is not widened). The 2 ± λ
attenuation law is not reproduced by this fast, sustained load (α ≈ 0.8, close to
linear-elastic rock); its base exponent, Lamé's 2, is what a slow pulse gives
(tests/test_attenuation_pulse.py). The validation-marked test repeats the passing checks at
the full resolution (a/8).
"""

import functools
import math

import numpy as np
import pytest

from rockblast.analysis import crush
from rockblast.empirical.stresses import attenuation_exponent, dynamic_stresses
from rockblast.materials.eos.jwl import ID as EOS_JWL
from rockblast.materials.library import get_material
from rockblast.sph.borehole import explosion_isentrope_C, isentrope_pressure
from rockblast.verification.confined import (
    FailureTracker,
    confined_charge,
    empirical_references,
    radial_stress_rows,
    rock_elastic_constants,
    run_confined,
    weibull_classes,
)
from rockblast.verification.setups import lattice

A = 0.05


def _disc(dx=A / 10, extent=12 * A):
    return lattice([0.0, 0.0], [extent, extent], dx)


# ----------------------------------------------------------------- crush.py, synthetic
def test_crushed_radius_of_a_sharp_disc():
    x = _disc()
    r = np.hypot(x[:, 0], x[:, 1])
    for rc in (2.0 * A, 3.3 * A):
        d = np.where(r < rc, 1.0, 0.0)
        assert crush.crushed_radius(x, d, A, A / 10) == pytest.approx(rc, abs=A / 10)


def test_crushed_radius_ignores_narrow_sectors_and_reports_no_crushing():
    x = _disc()
    r, th = crush.polar(x)
    d = np.where(r < 2.5 * A, 1.0, 0.0)
    d[(r < 8 * A) & (np.abs(th - 40.0) < 5.0)] = 1.0  # a crack: 11 % of the ring
    assert crush.crushed_radius(x, d, A, A / 10) == pytest.approx(2.5 * A, abs=A / 10)
    assert crush.crushed_radius(x, 0.5 * np.ones(len(x)), A, A / 10) == A


def test_radial_cracks_count_width_and_extent():
    dx = A / 10
    x = _disc(dx)
    r, th = crush.polar(x)
    d = np.where(r < 2.0 * A, 1.0, 0.0)
    for centre in (15.0, 50.0, 80.0):  # three cracks 6° wide from the crushed zone to 7a
        d[(r < 7.0 * A) & (np.abs(th - centre) < 3.0)] = 1.0
    out = crush.radial_cracks(x, d, 2 * A, 6 * A, dx, radius=4 * A)
    assert out["count"] == 3
    # bins ~ one spacing of arc (1.43° at r = 4a): 6° cracks cover 4–6 bins each
    assert out["crack_fraction"] == pytest.approx(3 * 6.0 / 90.0, abs=3 * 1.5 / 90)
    assert out["damaged_fraction"] == pytest.approx(out["crack_fraction"])
    assert np.allclose(out["angles_deg"], [15.0, 50.0, 80.0], atol=2.0)
    assert crush.crack_extent(x, d, quantile=1.0) == pytest.approx(7.0 * A, abs=A / 10)
    # a crack shorter than the annulus does not span it
    assert crush.radial_cracks(x, d, 2 * A, 8 * A, dx)["count"] == 0


def _ray(x, angle_deg, r0, r1, half_width):
    """Points within half_width of the segment from r0 to r1 along angle_deg."""
    u = np.array([np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))])
    s = x @ u
    return (s >= r0) & (s <= r1) & (np.abs(x @ np.array([-u[1], u[0]])) <= half_width)


def test_one_straight_crack_counts_once_two_rays_count_two():
    dx = A / 10
    x = _disc(dx)
    d = np.zeros(len(x))
    d[_ray(x, 37.0, 1.5 * A, 7.0 * A, 0.6 * dx)] = 1.0  # a thin crack, one or two particles
    assert crush.radial_cracks(x, d, 2 * A, 5 * A, dx)["count"] == 1
    d[_ray(x, 62.0, 1.5 * A, 7.0 * A, 0.6 * dx)] = 1.0
    out = crush.radial_cracks(x, d, 2 * A, 5 * A, dx)
    assert out["count"] == 2
    assert np.allclose(out["angles_deg"], [37.0, 62.0], atol=2.5)


def test_scattered_damage_and_tangential_damage_are_not_cracks():
    dx = A / 10
    x = _disc(dx)
    rng = np.random.default_rng(7)
    # 15 % of the particles damaged at random: small clusters, far below percolation (≈ 40 %
    # for side + diagonal neighbours), yet on the circle a quarter of the bins are hit, which
    # a per-circle count of damaged bins would take for a dozen cracks
    d = np.where(rng.random(len(x)) < 0.15, 1.0, 0.0)
    out = crush.radial_cracks(x, d, 2 * A, 5 * A, dx)
    assert out["damaged_fraction"] > 0.2
    assert out["count"] == 0
    r, th = crush.polar(x)
    arc = (np.abs(r - 3.5 * A) < 0.6 * dx) & (th > 20) & (th < 70)  # damage along a circle
    assert crush.radial_cracks(x, arc.astype(float), 2 * A, 5 * A, dx)["count"] == 0


def test_count_runs():
    assert crush.count_runs([0, 1, 1, 0, 1, 0, 0, 1]) == 3
    assert crush.count_runs([1, 1, 1]) == 1
    assert crush.count_runs([0, 0]) == 0


def test_power_law_fit_and_peak_compression():
    rr = np.array([1.5, 2, 3, 4, 6])
    P, alpha = crush.fit_power_law(rr, 3e9 * rr**-1.7)
    assert P == pytest.approx(3e9, rel=1e-10) and alpha == pytest.approx(1.7, rel=1e-10)
    t = np.linspace(0, 1, 101)[:, None]
    hist = -np.array([1.0, 2.0, 3.0]) * np.sin(np.pi * t)  # compression negative
    assert crush.peak_compression(hist) == pytest.approx(2.0)


def test_attenuation_estimate_is_where_the_law_reaches_the_strength():
    nu, P, fc = 0.27, 13e9, 182e6
    alpha = float(attenuation_exponent(nu, "shock"))
    rc = crush.crushed_radius_attenuation(A, P, fc, alpha)
    sr, _ = dynamic_stresses(rc, A, P, nu, "shock")
    assert float(sr) == pytest.approx(fc, rel=1e-12)
    # Kanchibotla's estimate is the same construction with the Lamé exponent 2
    assert crush.crushed_radius_kanchibotla(A, P, fc) == pytest.approx(
        crush.crushed_radius_attenuation(A, P, fc, 2.0), rel=1e-12
    )


def test_esen_estimate_by_hand():
    # P_b 4 GPa, E 100 GPa, ν 0.25 → K = 80 GPa, σc 200 MPa: CZI = 64e27/(80e9·4e16) = 20
    czi = crush.crushing_zone_index(4e9, 100e9, 0.25, 200e6)
    assert czi == pytest.approx(20.0, rel=1e-12)
    assert crush.crushed_radius_esen(A, 4e9, 100e9, 0.25, 200e6) == pytest.approx(
        0.812 * A * math.exp(0.219 * math.log(20.0)), rel=1e-12
    )


def test_radial_stress_is_the_rotated_tensor():
    rng = np.random.default_rng(3)
    x = rng.uniform(0.1, 1.0, (20, 2))
    S = rng.normal(0, 1e6, (20, 6))
    p = rng.normal(0, 1e6, 20)
    got = radial_stress_rows(x, S, p)
    for k in range(20):
        sig = np.array([[S[k, 0] - p[k], S[k, 3]], [S[k, 3], S[k, 1] - p[k]]])
        n = x[k] / np.linalg.norm(x[k])
        assert got[k] == pytest.approx(n @ sig @ n, rel=1e-12)


class _Steps:
    """A stand-in for the solver state: ids in a shuffled order, damage and pressure."""

    def __init__(self, order, damage, p):
        self.id, self.damage, self.p = order, damage, p


def test_failure_tracker_weights_pressure_by_damage_increments():
    n = 4
    tr = FailureTracker(n)
    rng = np.random.default_rng(5)
    D = np.zeros(n)
    pd, dd, dt = np.zeros(n), np.zeros(n), np.zeros(n)
    for _ in range(30):
        p = rng.normal(0.0, 1e8, n)
        Dn = np.minimum(D + rng.uniform(0.0, 0.05, n) * (rng.random(n) < 0.6), 1.0)
        order = rng.permutation(n)  # the solver reorders particles between steps
        tr.update(_Steps(order, Dn[order], p[order]))
        pd += p * (Dn - D)
        dd += Dn - D
        dt += np.where(p < 0, Dn - D, 0.0)
        D = Dn
    rec = tr.record()
    assert np.allclose(rec["p_damage"], pd / dd, rtol=1e-12)
    assert np.allclose(rec["damage_tension"], dt, rtol=1e-12)
    # damage accrued under compression only: the weighted pressure is a mean of positive p
    tr2 = FailureTracker(1)
    for p, d in ((2e8, 0.1), (-5e7, 0.1), (4e8, 0.4)):
        tr2.update(_Steps(np.array([0]), np.array([d]), np.array([p])))
    # the -5e7 step adds no damage (D stays 0.1), so p̄_D = (2e8·0.1 + 4e8·0.3)/0.4
    assert tr2.record()["p_damage"][0] == pytest.approx((2e8 * 0.1 + 4e8 * 0.3) / 0.4)
    assert tr2.record()["damage_tension"][0] == 0.0


def test_weibull_classes_unit_mean_equal_counts():
    cls, f = weibull_classes(40000, 6.0, 8, seed=2)
    assert np.all(np.bincount(cls) == 5000)
    assert np.all(np.diff(f) > 0)
    assert f.mean() == pytest.approx(1.0, abs=0.01)
    # the class means spread like the law: coefficient of variation of the Weibull law
    g1, g2 = math.gamma(1 + 1 / 6), math.gamma(1 + 2 / 6)
    cov = math.sqrt(g2 / g1**2 - 1.0)
    assert f.std() == pytest.approx(cov, rel=0.1)  # 8 classes keep ~95 % of the spread


def test_rock_elastic_constants_consistent():
    el = rock_elastic_constants(get_material("kalatongke_ore"))
    assert el["E"] == pytest.approx(2 * el["G"] * (1 + el["nu"]), rel=1e-12)
    assert el["K"] == pytest.approx(el["E"] / (3 * (1 - 2 * el["nu"])), rel=1e-12)


# ----------------------------------------------------------------- the SPH case
def explosion_pressure_jwl(name):
    """p of the JWL products at V = 1, E = E0 (constant-volume explosion state)."""
    eos_id, par = get_material(name).flatten()[:2]
    assert eos_id == EOS_JWL
    return float(isentrope_pressure(par, explosion_isentrope_C(par), 1.0))


@functools.cache
def reduced_run(rock_set, elastic=False, per_radius=6):
    """The reduced case (a/6, L = 15a), read at t_read: the P wave at the dashpots, before
    any reflection from them is back (verification/confined.py). Returns (meta, rock x, rock D,
    {r/a: peak −σ_rr})."""
    case = confined_charge(
        rock_set,
        per_radius=per_radius,
        extent=15.0,
        elastic=elastic,
        weibull_m=None if elastic else 6.0,
    )
    m = case.meta
    solver, times, hist, _, _ = run_confined(case)
    assert times[-1] == pytest.approx(m["t_read"], rel=1e-6)
    f = solver.fields()
    rock = f["material"] != m["explosive"]
    peaks = {q: crush.peak_compression(h) for q, h in hist.items()}
    return m, f["x"][rock], f["damage"][rock], peaks


def _sets(**xfails):
    """The two rock sets, those named in ``xfails`` marked strict xfail with that reason."""
    return [
        pytest.param(
            s, marks=pytest.mark.xfail(strict=True, raises=AssertionError, reason=xfails[s])
        )
        if s in xfails
        else s
        for s in ("el_aljibe", "kalatongke")
    ]


def test_reading_time_is_before_dashpot_reflections():
    m = reduced_run("el_aljibe")[0]
    # front: burn from the axis to the wall at D, then the P wave to the dashpots at L
    t_front_edge = m["a"] / m["D"] + (m["extent_m"] - m["a"]) / m["c_p"]
    assert m["t_read"] == pytest.approx(t_front_edge, rel=1e-12)
    assert m["p_applied"] == pytest.approx(explosion_pressure_jwl(m["explosive_name"]))


@pytest.mark.parametrize("rock_set", ["el_aljibe", "kalatongke"])
def test_peak_stress_and_attenuation_against_elastic_rock(rock_set, per_radius=6):
    """Peak radial compression against the same case with linear-elastic rock (same K, G),
    the independent reference: the fitted exponent α within ±15 % of the elastic run's and
    the peak at 1.5a within ±15 % of it; that peak within [0.7, 1.0]× the explosion-state
    pressure p_e of the JWL set (the programmed burn puts p_e on the products at V = 1; the
    wave carried into the rock cannot exceed it, and cylindrical spreading alone takes it
    to (a/1.5a)^½ = 0.82 p_e). The measured α (≈ 0.8) is well below the dynamic
    attenuation law's 2 ± λ (Cui et al. 2023): that law is NOT reproduced (the load is
    sustained, the rock intact: docs/rht.md), see the xfail test below."""
    m, _x, _d, peaks = reduced_run(rock_set, per_radius=per_radius)
    _me, _xe, _de, epeaks = reduced_run(rock_set, elastic=True, per_radius=per_radius)
    qs = sorted(peaks)
    pk = np.array([peaks[q] for q in qs])
    assert np.all(np.diff(pk) < 0)
    alpha = crush.fit_power_law(qs, pk)[1]
    alpha_el = crush.fit_power_law(qs, [epeaks[q] for q in qs])[1]
    assert alpha == pytest.approx(alpha_el, rel=0.15)
    assert pk[0] == pytest.approx(epeaks[qs[0]], rel=0.15)
    pe = explosion_pressure_jwl(m["explosive_name"])
    assert 0.7 * pe <= pk[0] <= 1.0 * pe


def _rc(m, x, d):
    return crush.crushed_radius(x, d, m["a"], m["dx"], r_max=0.9 * m["extent_m"])


@pytest.mark.parametrize(
    "rock_set",
    _sets(
        el_aljibe="fast, sustained load: α of the probes beyond r_c ≈ 0.84 is ≈ 50 % below the "
        "stress-wave-zone 2 − λ = 1.73; the law's base exponent is the quasi-static Lamé "
        "2, which tests/test_attenuation_pulse.py reproduces with a slow pulse",
        kalatongke="fast, sustained load: α of the probes beyond r_c ≈ 0.87 is ≈ 45 % below the "
        "stress-wave-zone 2 − λ = 1.61 (see the El Aljibe reason)",
    ),
)
def test_attenuation_law_beyond_the_crushed_zone(rock_set):
    """σ_peak = P (r/a)^−α with α = 2 − λ in the stress-wave zone beyond r_c (Cui et al.
    2023; the shock-zone 2 + λ applies inside r_c, where there are too few probes to fit)."""
    m, x, d, peaks = reduced_run(rock_set)
    rc = _rc(m, x, d)
    qs = [q for q in sorted(peaks) if q * m["a"] > rc]
    if len(qs) < 4:  # a set-up failure, not the documented gap (pytest.fail is no assert)
        pytest.fail(f"only {len(qs)} probes beyond r_c to fit")
    alpha = crush.fit_power_law(qs, [peaks[q] for q in qs])[1]
    assert alpha == pytest.approx(float(attenuation_exponent(m["nu"], "stress")), rel=0.25)


@pytest.mark.parametrize(
    "rock_set",
    _sets(
        kalatongke="the crushed shell is < 1 spacing thick: the hole opens to ≈ 1.43a and "
        "D ≥ 0.9 is reached only next to the wall (ε_f = D1(p* − p_t*) ≈ 2 at the "
        "wall, D1 = 0.04: the confined rock flows instead of crushing)"
    ),
)
def test_crushed_zone_beyond_the_expanded_wall(rock_set, per_radius=6):
    """r_c at least two particle spacings beyond the CURRENT hole wall (the innermost rock
    particle: the hole expands)."""
    m, x, d, _ = reduced_run(rock_set, per_radius=per_radius)
    wall = crush.polar(x)[0].min()
    rc = crush.crushed_radius(x, d, m["a"], m["dx"], r_max=0.9 * m["extent_m"])
    assert rc >= wall + 2 * m["dx"]


@pytest.mark.parametrize(
    "rock_set",
    _sets(
        el_aljibe="r_c ≈ 2.6a is ≈ 2.5× Esen's 1.03a from the applied 2.02 GPa, where CZI ≈ 2.9 "
        "is at the formula's no-crushing edge (r_c = r0 at CZI ≈ 2.6; with the nominal "
        "ρ0D²/8 = 4.37 GPa Esen gives 1.71a)",
        kalatongke="r_c ≈ 1.5a is ≈ 0.48× Esen's 3.23a from the applied 6.85 GPa",
    ),
)
def test_crushed_radius_against_esen(rock_set):
    """r_c within [0.7, 1.5]× Esen et al. (2003) computed with the pressure the simulation
    applies (the JWL explosion-state pressure p_e), not the nominal ρ0D²/8."""
    m, x, d, _ = reduced_run(rock_set)
    rc = crush.crushed_radius(x, d, m["a"], m["dx"], r_max=0.9 * m["extent_m"])
    pe = explosion_pressure_jwl(m["explosive_name"])
    fc = get_material(m["rock"]).strength.fc
    r_esen = crush.crushed_radius_esen(m["a"], pe, m["E"], m["nu"], fc)
    assert 0.7 * r_esen <= rc <= 1.5 * r_esen


def _estimates(m):
    """Esen et al. 2003 and Kanchibotla et al. 1999, each from the nominal ρ0D²/8 and from
    the applied explosion-state pressure p_e (in metres)."""
    e = empirical_references(m)
    return [
        m["a"] * e[f"rc_{k}_{t}"] for k in ("esen", "kanchibotla") for t in ("nominal", "applied")
    ]


@pytest.mark.parametrize(
    "rock_set",
    _sets(
        kalatongke="r_c ≈ 1.5a is below the smallest estimate, Esen from p_e (3.23a): the "
        "ductile ore set (D1 = 0.04, ε_min = 0.015) flows and opens the hole to ≈ 1.43a "
        "instead of crushing"
    ),
)
def test_crushed_radius_within_the_spread_of_the_estimates(rock_set):
    """No published formula is calibrated for these rocks (Esen's on concrete blocks, used
    here at the edge of its range for El Aljibe), and the formulas differ by factors of 2–5:
    r_c must lie within the spread of Esen and Kanchibotla, each from the nominal and the
    applied pressure."""
    m, x, d, _ = reduced_run(rock_set)
    est = _estimates(m)
    assert min(est) <= _rc(m, x, d) <= max(est)


@pytest.mark.parametrize(
    "rock_set",
    _sets(
        el_aljibe="a broad damaged zone, not a few narrow cracks: at a/6 no connected D ≥ 0.5 "
        "cluster runs from r_c to 2r_c; at a/8 seven do, but they cover 64 % of "
        "r = 1.5r_c"
    ),
)
def test_radial_cracks_run_outwards(rock_set):
    """At least two cracks (connected D ≥ 0.5 clusters running from r_c out to 2r_c,
    counted on r = 1.5r_c) covering ≤ 50 % of that circle, and less damage far out than
    at 1.5r_c (nothing breaks at the dashpots)."""
    m, x, d, _ = reduced_run(rock_set)
    rc = crush.crushed_radius(x, d, m["a"], m["dx"], r_max=0.9 * m["extent_m"])
    cracks = crush.radial_cracks(x, d, rc, 2 * rc, m["dx"], radius=1.5 * rc)
    assert cracks["count"] >= 2
    assert 0.0 < cracks["crack_fraction"] <= 0.5
    r = crush.polar(x)[0]
    far = r > 0.8 * m["extent_m"]
    assert d[far].mean() < 0.5 * d[np.abs(r - 1.5 * rc) < m["dx"]].mean()


@pytest.mark.validation
@pytest.mark.parametrize("rock_set", ["el_aljibe", "kalatongke"])
def test_confined_charge_full_resolution(rock_set):
    """The passing checks again at the resolution of validation/confined_charge.py (a/8)."""
    test_peak_stress_and_attenuation_against_elastic_rock(rock_set, per_radius=8)
    if rock_set == "el_aljibe":
        test_crushed_zone_beyond_the_expanded_wall(rock_set, per_radius=8)
