"""Gauges: the USBM fit recovers known site constants, the charge per delay by hand, and a
synthetic run folder's gauges give back the law they were made from (table, figures,
report section)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rockblast.design import load_design
from rockblast.empirical.vibration import charge_per_delay, fit_usbm, usbm_ppv
from rockblast.io.csv import write_history_csv
from rockblast.report import gauges as gg
from rockblast.report import write_report

ROOT = Path(__file__).resolve().parents[1]
K, BETA = 1140.0, 1.6  # mm/s, -: the synthetic site's law


def test_usbm_fit_recovers_k_and_beta_from_noisy_records():
    rng = np.random.default_rng(4)
    sd = np.geomspace(2.0, 80.0, 400)
    # log-normal scatter of 3 %: the estimates' standard errors are ~0.2 % (K) and
    # ~0.1 % (β) for 400 records over 1.6 decades, so 1 % is > 4 standard errors
    ppv = K * sd**-BETA * np.exp(rng.normal(0.0, 0.03, sd.size))
    fit = fit_usbm(sd, ppv)
    assert fit["k"] == pytest.approx(K, rel=0.01)
    assert fit["beta"] == pytest.approx(BETA, rel=0.01)
    assert fit["n"] == 400 and fit["r2"] > 0.99
    exact = fit_usbm(sd[:5], K * sd[:5] ** -BETA)
    assert exact["k"] == pytest.approx(K, rel=1e-9) and exact["beta"] == pytest.approx(BETA)


def test_usbm_fit_needs_two_distances():
    from rockblast.errors import InputError

    with pytest.raises(InputError):
        fit_usbm([3.0, 3.0], [10.0, 12.0])


def test_charge_per_delay_by_hand():
    # 30 kg at 0 ms and 20 kg at 5 ms fire within 8 ms (50 kg); 10 kg at 17 ms, 35 kg at 30 ms
    assert charge_per_delay([30, 20, 10, 35], [0.0, 0.005, 0.017, 0.030]) == 50.0
    # 8 ms apart is a new delay
    assert charge_per_delay([30, 20], [0.0, 0.008]) == 30.0
    assert charge_per_delay([5.0], [0.0]) == 5.0


def _gauge_folder(folder, design, w):
    """monitors/NAME.csv for every gauge of ``design``: a pulse whose peak speed follows
    PPV = K (R/√W)^−β, R the gauge's distance to the charge; pressure and stress pulses."""
    pos = gg.gauge_positions(design)
    (folder / "monitors").mkdir(parents=True)
    t = np.linspace(0.0, 0.02, 401)
    cols = ["time_s", "step", "v_x_m_s", "v_y_m_s", "p_Pa"]
    cols += [f"stress_{c}_Pa" for c in gg.VOIGT]
    want = {}
    for name, p in pos.items():
        r = gg.charge_distance(design, p)
        peak = usbm_ppv(r, w, K, BETA) / 1e3  # m/s
        pulse = np.exp(-(((t - 0.004) / 5e-4) ** 2))  # peak on a sample
        v = peak * pulse
        sig = np.zeros((t.size, 6))
        sig[:, 0] = -2e6 * pulse  # uniaxial: von Mises = |σxx|
        data = np.column_stack([t, np.arange(t.size), 0.6 * v, -0.8 * v, 1e6 * pulse, sig])
        write_history_csv(folder / "monitors" / f"{name}.csv", cols, data)
        want[name] = (r, 1e3 * peak)
    # a face cluster (no pressure column) is not a gauge
    write_history_csv(
        folder / "monitors" / "fragment_1.csv",
        ["time_s", "v_x_m_s", "v_y_m_s"],
        np.column_stack([t, t, t]),
    )
    return want


def test_gauges_of_a_synthetic_run_give_back_their_law(tmp_path):
    d = load_design(ROOT / "examples" / "el_aljibe.toml")
    w = 95.0  # kg per delay
    want = _gauge_folder(tmp_path, d, w)
    assert set(want) == {"gauge_back_2m", "gauge_back_4m", "gauge_back_5m", "gauge_below_2m"}
    hist = gg.read_gauges(tmp_path)
    assert set(hist) == set(want)
    rows = gg.ppv_table(hist, gg.gauge_positions(d), d, w)
    for r in rows:
        dist, ppv = want[r["name"]]
        assert r["distance_m"] == pytest.approx(dist)
        assert r["scaled_distance"] == pytest.approx(dist / np.sqrt(w))
        assert r["ppv_mm_s"] == pytest.approx(ppv, rel=1e-3)  # the sampled pulse's peak
        assert r["peak_pressure_mpa"] == pytest.approx(1.0, rel=1e-3)
    fit = gg.fit_table(rows)
    assert fit["k"] == pytest.approx(K, rel=2e-3) and fit["beta"] == pytest.approx(BETA, rel=2e-3)
    fig = gg.plot_gauge_histories(hist, tmp_path / "g.png", title="el_aljibe, preset quick")
    pressure, speed, mises = fig.axes
    line = pressure.get_lines()[0]
    name = line.get_label()
    assert np.allclose(line.get_ydata(), 1e-6 * hist[name]["p"])
    assert np.allclose(speed.get_lines()[0].get_ydata(), np.linalg.norm(hist[name]["v"], axis=1))
    assert np.allclose(mises.get_lines()[0].get_ydata(), -1e-6 * hist[name]["stress"][:, 0])
    assert "el_aljibe" in pressure.get_title()
    fig = gg.plot_ppv(rows, fit, tmp_path / "ppv.png", w, site={"k": 700.0, "beta": 1.5})
    lines = fig.axes[0].get_lines()
    xs, ys = lines[1].get_data()
    assert np.allclose(ys, fit["k"] * np.asarray(xs) ** -fit["beta"])
    xs, ys = lines[2].get_data()
    assert np.allclose(ys, 700.0 * np.asarray(xs) ** -1.5) and "site" in lines[2].get_label()


def test_report_has_the_gauge_section(tmp_path):
    d = load_design(ROOT / "examples" / "el_aljibe.toml")
    w = 95.0
    _gauge_folder(tmp_path, d, w)
    summary = {"case": "el_aljibe", "preset": "quick", "charge_per_delay_kg": w, "face": []}
    write_report(tmp_path, summary, design=d, figures=("gauges", "ppv"))
    text = (tmp_path / "report.md").read_text()
    assert "## Gauges" in text
    assert f"PPV = {K:.4g} (R/√W)^−{BETA:.3g} mm/s" in text
    assert "![Gauge histories](gauges.png)" in text and "(ppv.png)" in text
    assert "| gauge_back_4m |" in text


def test_charge_distance_by_hand():
    """El Aljibe's gauge 2 m behind the hole, (−8.5, 6) m: the hole axis from the collar
    c = (−7.402, 11.6) m with unit direction u = (sin 11.5°, −cos 11.5°); the charge runs
    from 2.5 m to 12.9 m along it. The point's foot lies inside the charge, so the
    distance is the perpendicular |(p − c) × u|; before any hole fired, all count."""
    d = load_design(ROOT / "examples" / "el_aljibe.toml")
    i = np.radians(11.5)
    u = np.array([np.sin(i), -np.cos(i)])
    r = np.array([-8.5, 6.0]) - np.array([-7.402, 11.6])
    along = r @ u
    assert 2.5 < along < 12.9
    expected = abs(r[0] * u[1] - r[1] * u[0])
    assert gg.charge_distance(d, [-8.5, 6.0]) == pytest.approx(expected, rel=1e-12)
    assert gg.charge_distance(d, [-8.5, 6.0], time=-1.0) == pytest.approx(expected, rel=1e-12)
