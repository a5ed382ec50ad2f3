"""Size distributions: passing curve by hand; Rosin–Rammler and Swebrec fits recover the
parameters of mass-weighted samples drawn by inverse-CDF sampling.

Tolerance from the sample size: N equal-mass fragments with sizes x = P⁻¹(u), u uniform,
are a sample of the mass distribution. The sample quantile at level p has, asymptotically,
var(ln x̂_p) = p(1 − p)/(N g_p²), cov(ln x̂_p, ln x̂_q) = p(1 − q)/(N g_p g_q) (p ≤ q), with
g = dP/d ln x at the quantile (e.g. Serfling 1980, Thm 2.3.3). Parameters that reproduce a
set of quantiles have covariance J⁺ Σ J⁺ᵀ, J = ∂ ln x_p/∂ ln θ. The least-squares fit on the
whole curve is about as precise, so 5 such standard errors is a generous, justified bound.
"""

import math
from pathlib import Path

import numpy as np
import pytest

from rockblast.analysis.distribution import (
    PASSING,
    broken_rock,
    fit_rosin_rammler,
    fit_swebrec,
    kuz_ram_of,
    passing_curve,
    passing_sizes,
    plot_distribution,
)
from rockblast.empirical.fragmentation import (
    kuz_ram_x50,
    rosin_rammler_passing,
    rosin_rammler_size,
    swebrec_passing,
    swebrec_size,
)

ROOT = Path(__file__).resolve().parents[1]
N = 20000
LEVELS = np.array([0.1, 0.3, 0.5, 0.7, 0.9, 0.98])


def quantile_sigma(size_fn, passing_fn, theta, n=N, levels=LEVELS):
    """Standard errors of ln θ from the asymptotics of sample quantiles (module docstring)."""
    lt = np.log(theta)
    lnx = lambda q: np.log(size_fn(levels, *np.exp(q)))
    x = np.exp(lnx(lt))
    h = 1e-6
    g = (passing_fn(x * math.exp(h), *theta) - passing_fn(x * math.exp(-h), *theta)) / (2 * h)
    p = levels
    cov = np.minimum.outer(p, p) * (1 - np.maximum.outer(p, p)) / (n * np.outer(g, g))
    jac = np.stack([(lnx(lt + h * e) - lnx(lt - h * e)) / (2 * h) for e in np.eye(lt.size)], axis=1)
    jp = np.linalg.pinv(jac)
    return np.sqrt(np.diag(jp @ cov @ jp.T))


def test_passing_curve_by_hand():
    sizes = [0.1, 0.3, 0.2, 0.3]
    masses = [1.0, 2.0, 3.0, 4.0]
    x, p = passing_curve(sizes, masses)
    assert x.tolist() == [0.1, 0.2, 0.3]
    assert p == pytest.approx([0.1, 0.4, 1.0])  # 1/10, (1+3)/10, (1+3+2+4)/10
    _, mid = passing_curve(sizes, masses, "mid")
    assert mid == pytest.approx([0.05, 0.25, 0.7])
    _, count = passing_curve([3.0, 1.0, 2.0, 4.0])
    assert count == pytest.approx([0.25, 0.5, 0.75, 1.0])


def test_rosin_rammler_fit_recovers_parameters():
    theta = (0.35, 1.4)
    x = rosin_rammler_size(np.random.default_rng(5).random(N), *theta)
    fit = fit_rosin_rammler(x)
    sig = quantile_sigma(rosin_rammler_size, rosin_rammler_passing, theta)
    assert sig[0] < 0.02 and sig[1] < 0.02  # the bound is tight enough to mean something
    got = np.log([fit.params["x50"], fit.params["n"]])
    assert np.all(np.abs(got - np.log(theta)) < 5 * sig)
    assert fit.params["xc"] == pytest.approx(
        fit.params["x50"] / math.log(2) ** (1 / fit.params["n"])
    )
    # fitting only sizes ≥ min_size (the finer mass still counts in P) stays unbiased
    cut = fit_rosin_rammler(x, min_size=0.2)
    assert cut.n_points == np.count_nonzero(x >= 0.2)
    got = np.log([cut.params["x50"], cut.params["n"]])
    assert np.all(np.abs(got - np.log(theta)) < 5 * sig)
    # the ECDF is within the Dvoretzky–Kiefer–Wolfowitz band of width √(ln(2/α)/2N), α = 1e-6
    assert fit.max_error < math.sqrt(math.log(2e6) / (2 * N)) + 1 / N


def test_swebrec_fit_recovers_parameters():
    theta = (0.3, 1.5, 2.5)
    x = swebrec_size(np.random.default_rng(9).random(N), *theta)
    fit = fit_swebrec(x)
    sig = quantile_sigma(swebrec_size, swebrec_passing, theta)
    got = np.log([fit.params["x50"], fit.params["xmax"], fit.params["b"]])
    assert np.all(np.abs(got - np.log(theta)) < 5 * sig), (got, np.log(theta), sig)
    assert fit.params["xmax"] >= x.max()
    # a Rosin–Rammler fit of the same sample is visibly worse (Swebrec's fine tail)
    assert fit_rosin_rammler(x).rmse > 5 * fit.rmse


def test_plot_puts_simulation_fits_and_kuz_ram_on_one_figure(tmp_path):
    x = rosin_rammler_size(np.random.default_rng(2).random(500), 0.4, 1.2)
    fit = fit_rosin_rammler(x)
    path = tmp_path / "psd.png"
    fig = plot_distribution(x, path=path, fits=[fit], kuz_ram={"x50": 0.5, "n": 1.1, "xmax": 2.0})
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    lines = {ln.get_label().split(" (")[0].split(" ")[0]: ln for ln in fig.axes[0].get_lines()}
    assert set(lines) == {"simulation", "P20/P50/P80", "rosin–rammler", "Kuz-Ram"}
    kr = [ln for ln in fig.axes[0].get_lines() if ln.get_label().startswith("Kuz-Ram (")][0]
    xs, ys = kr.get_data()  # plotted in cm and %
    assert np.allclose(ys, 100 * rosin_rammler_passing(np.asarray(xs) / 100, 0.5, 1.1))
    b = 2 * math.log(2) * math.log(2.0 / 0.5) * 1.1
    sw = [ln for ln in fig.axes[0].get_lines() if ln.get_label().startswith("Kuz-Ram Swebrec")][0]
    xs, ys = sw.get_data()
    assert np.allclose(ys, 100 * swebrec_passing(np.asarray(xs) / 100, 0.5, 2.0, b))
    # one unit on the plot: every size in the legend is in cm, as the axis
    labels = " ".join(ln.get_label() for ln in fig.axes[0].get_lines())
    assert "x50 50 cm" in labels and "xmax 200 cm" in labels and " m," not in labels
    assert fig.axes[0].get_xlabel() == "fragment size (cm)"


# -- broken rock: percentiles of a constructed set, the in-situ block left out ----------------

X50, NRR = 0.30, 1.2  # Rosin–Rammler of the constructed broken rock (m, -)
M = 4000


def constructed_set():
    """M equal masses at the quantiles x_i = F⁻¹((i − ½)/M) of a Rosin–Rammler F: the
    mid-step passing curve equals F at every x_i (passing_sizes' docstring), so P20/P50/P80
    are F⁻¹(0.2/0.5/0.8) up to the log-linear interpolation between neighbours (< 0.1 %)."""
    u = (np.arange(M) + 0.5) / M
    return rosin_rammler_size(u, X50, NRR), np.full(M, 2.5)


def test_passing_sizes_of_a_constructed_set():
    x, m = constructed_set()
    got = passing_sizes(np.random.default_rng(0).permutation(x), m)
    want = rosin_rammler_size(np.array(PASSING), X50, NRR)
    assert np.allclose(got, want, rtol=1e-3)


def test_broken_rock_leaves_the_unbroken_block_out():
    x, m = constructed_set()
    block = 25.7  # the unbroken bench: one fragment holding 81 % of the mass
    sizes, masses = np.append(x, block), np.append(m, 4.2 * m.sum())
    in_situ = np.zeros(sizes.size, bool)
    in_situ[-1] = True
    # counted with the rest, the block is P20 = P50 = P80 on the sieve curve (the symptom)
    xs, up = passing_curve(sizes, masses)
    assert [xs[np.searchsorted(up, q)] for q in PASSING] == [block] * 3
    out = broken_rock(sizes, masses, in_situ)
    want = rosin_rammler_size(np.array(PASSING), X50, NRR)
    assert [out["p20_m"], out["p50_m"], out["p80_m"]] == pytest.approx(want, rel=1e-3)
    assert out["mass_fraction"] == pytest.approx(1 / 5.2)
    assert out["in_situ"] == {"fragments": 1, "mass": 4.2 * m.sum(), "largest_m": block}
    assert out["fragments"] == M
    # uniformity of the broken rock: the fit recovers n of the constructed set
    assert out["rosin_rammler"]["n"] == pytest.approx(NRR, rel=0.01)
    assert out["rosin_rammler"]["x50"] == pytest.approx(X50, rel=0.01)


def test_unresolved_broken_rock_is_not_fitted():
    x, m = constructed_set()
    # two thirds of the mass is finer than 0.4 m: a fit above 0.4 m would be the tail's only
    assert rosin_rammler_passing(0.4, X50, NRR) > 0.5
    out = broken_rock(x, m, np.zeros(x.size, bool), min_size=0.4)
    assert out["rosin_rammler"] is None and out["swebrec"] is None
    assert "not fitted" in out["fit_note"]
    assert out["p50_m"] == pytest.approx(X50, rel=1e-3)  # the percentiles stay


def test_plot_marks_the_broken_rocks_percentiles_without_the_block():
    x, m = constructed_set()
    sizes, masses = np.append(x, 25.7), np.append(m, 4 * m.sum())
    in_situ = np.arange(sizes.size) == sizes.size - 1
    fig = plot_distribution(sizes, masses, in_situ=in_situ)
    lines = {ln.get_label().split(" ")[0]: ln for ln in fig.axes[0].get_lines()}
    xs, ys = lines["P20/P50/P80"].get_data()
    assert np.allclose(np.asarray(xs) / 100, rosin_rammler_size(np.array(PASSING), X50, NRR), 1e-3)
    assert list(ys) == [20, 50, 80]
    step_x = np.asarray(lines["simulation"].get_data()[0])
    assert step_x.max() == pytest.approx(100 * x.max())  # the block is not on the curve
    assert "80 % of the mass left out" in lines["simulation"].get_label()


def test_kuz_ram_of_el_aljibe_by_hand():
    from rockblast.design import blast_summary, load_design

    d = load_design(ROOT / "examples" / "el_aljibe.toml")
    s = blast_summary(d)
    kr = kuz_ram_of(d, s)
    # el_aljibe_rock: rho 2714, K = A1 = 75 GPa, G = 41.6 GPa -> E = 9KG/(3K+G) = 105 GPa
    # >= 50 GPa, so HF = UCS/5 = 182/5; RDI = 25 x 2.714 - 50; RMD 50, JF 0 (assumed)
    a = 0.06 * (50 + 0 + (25 * 2.714 - 50) + 182 / 5)
    assert kr["rock_factor"] == pytest.approx(a, rel=1e-9)
    # RWS: specific energy E0/rho0 of the emulsion over ANFO's (2.757e9/1177.5, 2.484e9/931)
    rws = 100 * (2.757e9 / 1177.5) / (2.484e9 / 931.0)
    assert kr["rws"] == pytest.approx(rws, rel=1e-9)
    q, k = s["charge_mass_kg"][0], s["powder_factor_total_kg_m3"]
    assert kr["x50"] == pytest.approx(kuz_ram_x50(a, k, q, rws), rel=1e-12)
    assert kr["p50_m"] == pytest.approx(kr["x50"], rel=1e-12)
    assert kr["xmax"] == pytest.approx(min(4.9, s["burden_mean_m"][0]))
