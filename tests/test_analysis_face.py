"""Face response analysis against synthetic histories with a known closed form.

Ramp v(t) = V (1 − exp(−(t − t0)/τ)) for t > t0: first motion at level f·V is
t0 + τ ln(1/(1 − f)); the time the curve reaches a level L is t0 + τ ln(V/(V − L)), so the
99 % time of a steady estimate V̂ is t0 + τ ln(V/(V − 0.99 V̂)) and t0 + τ ln 100 for V̂ = V.
An additive disturbance bounded by a (oscillation amplitude plus 4σ of noise) moves a
crossing of level L within [t(L − a), t(L + a)].
"""

import math

import numpy as np
import pytest

from rockblast.analysis.face import (
    compare,
    face_profile,
    face_response,
    face_speed,
    fit_velocity_height,
    mape,
    plateau,
)

V, T0, TAU = 18.0, 2.0e-3, 3.0e-3
T = np.linspace(0.0, 0.06, 2401)
DT = T[1] - T[0]


def ramp(t):
    return np.where(t > T0, V * (1.0 - np.exp(-(t - T0) / TAU)), 0.0)


def t_level(level):
    """Time the clean ramp reaches ``level`` (inf if never)."""
    return T0 + TAU * math.log(V / (V - level)) if level < V else math.inf


def test_clean_ramp_steady_and_99_percent_time():
    r = face_response(T, ramp(T))
    eps = r.steady_velocity / V - 1
    assert abs(eps) < 2e-3  # brief: within 1 %; the plateau fit does better on a clean ramp
    # the crossing of 0.99 V̂ on a smooth tail: within a sample of the closed form
    assert r.response_time == pytest.approx(t_level(0.99 * r.steady_velocity), abs=2 * DT)
    # and hence within the shift that |ε| < 0.2 % allows from t0 + τ ln 100
    tol = TAU * math.log(0.01 / (1 - 0.99 * (1 - 2e-3)))
    assert abs(r.response_time - (T0 + TAU * math.log(100))) <= abs(tol) + 2 * DT
    assert r.first_motion == pytest.approx(T0 + TAU * math.log(1 / 0.99), abs=DT)
    assert r.plateau.found and r.plateau.start > T0 + 3 * TAU


def test_noisy_oscillating_ramp():
    rng = np.random.default_rng(7)
    amp, sigma = 0.002 * V, 0.001 * V
    v = ramp(T) + amp * np.sin(2 * np.pi * T / (TAU / 2)) * (T > T0)
    v = v + sigma * rng.standard_normal(T.size)
    r = face_response(T, v)
    vh = r.steady_velocity
    assert abs(vh / V - 1) < 0.01
    a = amp + 4 * sigma
    assert t_level(0.99 * vh - a) - DT <= r.response_time <= t_level(0.99 * vh + a) + DT
    assert t_level(0.01 * vh - a) - DT <= r.first_motion <= t_level(0.01 * vh + a) + DT
    assert r.first_motion == pytest.approx(T0, abs=0.02 * TAU + DT)


def test_plateau_then_deceleration_uneven_sampling():
    """A plateau followed by a slow decline (fragment braking), sampled unevenly: the steady
    value is the plateau, not an average of the decline."""
    rng = np.random.default_rng(1)
    t = np.sort(rng.uniform(0.0, 0.06, 2400))
    v = ramp(t) * np.where(t > 0.03, 1 - 5 * (t - 0.03), 1.0)
    p = plateau(t, v)
    assert abs(p.value / V - 1) < 0.01
    assert p.end <= 0.035


def test_overshoot_ringing_settles():
    """Damped ringing about V (overshoot of 13.5 % at its first peak)."""
    v = np.where(
        T > T0, V * (1 - np.exp(-(T - T0) / TAU) * np.cos(np.pi * (T - T0) / (2 * TAU))), 0.0
    )
    assert abs(plateau(T, v).value / V - 1) < 0.01


def test_face_speed_normal_component():
    v = np.array([[3.0, 4.0], [1.0, 0.0]])
    assert np.allclose(face_speed(v), [5.0, 1.0])
    assert np.allclose(face_speed(v, normal=[2.0, 0.0]), [3.0, 1.0])


def test_quadratic_fit_recovers_coefficients_and_convexity():
    h = np.array([9.72, 7.56, 6.52, 4.97, 3.02])
    eta = h / 11.6
    fit = fit_velocity_height(h, 10 + 30 * eta - 25 * eta**2, 11.6)
    assert (fit.a, fit.b, fit.c) == pytest.approx((10, 30, -25), abs=1e-9)
    assert fit.r2 == pytest.approx(1.0)
    assert fit.convex and fit.eta_peak == pytest.approx(0.6)
    assert not fit_velocity_height(h, 10 - 30 * eta + 25 * eta**2, 11.6).convex
    # noisy data: least squares solves the normal equations A^T A c = A^T v
    v = np.array([14.03, 18.24, 18.61, 17.14, 16.51])
    A = np.stack([np.ones(5), eta, eta**2], axis=1)
    c = np.linalg.solve(A.T @ A, A.T @ v)
    fit = fit_velocity_height(h, v, 11.6)
    assert (fit.a, fit.b, fit.c) == pytest.approx(tuple(c), rel=1e-9)
    assert fit.convex  # the measured profile bulges, as the paper says


def test_mape_against_hand_computation_of_the_paper_columns():
    """published-cases.md §1: LS-DYNA model against the test. Hand: |17.50−14.03|/14.03 = 24.733 %,
    0.02/18.24 = 0.110 %, 3.39/18.61 = 18.216 %, 0.76/17.14 = 4.434 %, 0.72/16.51 = 4.361 %
    → mean 10.371 %; response: 2.4/23.1 = 10.390 %, 2.7/23.6 = 11.441 %, 0.7/23.8 = 2.941 %,
    1.0/24.1 = 4.149 %, 3.2/24.5 = 13.061 % → 8.396 % (the paper quotes 10.3 % and 8.4 %)."""
    test_v = [14.03, 18.24, 18.61, 17.14, 16.51]
    model_v = [17.50, 18.22, 22.00, 17.90, 17.23]
    assert mape(model_v, test_v) == pytest.approx(10.371, abs=1e-3)
    assert mape([20.7, 20.9, 23.1, 23.1, 21.3], [23.1, 23.6, 23.8, 24.1, 24.5]) == pytest.approx(
        8.396, abs=1e-3
    )
    rb = [15.0, 18.0, 19.0, 17.0, 16.0]
    c = compare(rb, test_v, model=model_v)
    assert c.error_percent[0] == pytest.approx(100 * 0.97 / 14.03)
    assert c.model_error_percent[1] == pytest.approx(-100 * 0.02 / 18.24)
    assert c.model_mape_percent == pytest.approx(10.371, abs=1e-3)
    hand = (0.97 / 14.03 + 0.24 / 18.24 + 0.39 / 18.61 + 0.14 / 17.14 + 0.51 / 16.51) / 5 * 100
    assert c.mape_percent == pytest.approx(hand)
    table = c.to_markdown("v0", "m/s")
    assert table.count("\n") == 7 and "10.4" in table.splitlines()[-1]


def test_face_profile_is_the_outermost_rock_per_height():
    rng = np.random.default_rng(3)
    x = rng.uniform([0, 0], [5, 10], (2000, 2))
    rock = rng.random(2000) < 0.7
    prof = face_profile(x, 1.0, mask=rock, height_range=(0.0, 10.0))
    assert np.allclose(prof.height, np.arange(10) + 0.5)
    for k in range(10):  # brute force per bin
        inside = rock & (x[:, 1] >= k) & (x[:, 1] < k + 1)
        assert prof.front[k] == x[inside, 0].max()
    left = face_profile(x, 1.0, mask=rock, height_range=(0.0, 12.0), direction=-1.0)
    assert left.front[3] == x[rock & (x[:, 1] >= 3) & (x[:, 1] < 4), 0].min()
    assert np.all(np.isnan(left.front[10:]))


def test_face_profile_history_follows_a_translating_face_and_ignores_non_rock():
    from rockblast.analysis.face import face_profile_history

    # a face leaning back 0.5 m per metre of height, moving out at 10 m/s; particle 0 is
    # stemming thrown far out and must not count as the face
    z = np.repeat(np.arange(0.05, 4.0, 0.1), 20)
    x = np.tile(np.linspace(-5.0, 0.0, 20), 40) - 0.5 * z
    ids = np.arange(z.size)
    is_rock = np.ones(z.size, bool)
    is_rock[0] = False
    snaps = []
    for t in (0.0, 0.01, 0.02):
        pos = np.column_stack([x + 10.0 * t, z])
        pos[0] = [30.0, 0.05]
        order = np.random.default_rng(1).permutation(z.size)  # snapshots need not be sorted
        snaps.append({"time": t, "x": pos[order], "id": ids[order]})
    h = face_profile_history(snaps, is_rock, bin_width=0.5, height_range=(0.0, 4.0))
    assert h["front_m"].shape == (3, 8)
    # outermost point of each 0.5 m bin: the lowest row in it, at x = −0.5 z_low + 10 t
    z_low = np.arange(0.05, 4.0, 0.5)
    for k, t in enumerate(h["time_s"]):
        np.testing.assert_allclose(h["front_m"][k], -0.5 * z_low + 10.0 * t, atol=1e-12)


def test_displacement_onset_of_a_uniformly_accelerated_cluster():
    """x = x0 + ½ a (t − t1)² after t1 reaches the threshold d at t1 + √(2d/a); the sampled
    record's linear interpolation is within (Δt·a·t_onset)·Δt of it."""
    from rockblast.analysis.face import displacement_onset_time

    t = np.linspace(0.0, 0.02, 2001)
    a, t1 = 2.0e3, 4e-3
    s = np.where(t > t1, 0.5 * a * (t - t1) ** 2, 0.0)
    direction = np.array([np.cos(0.3), np.sin(0.3)])
    x = np.array([1.0, 2.0]) + s[:, None] * direction
    exact = t1 + np.sqrt(2 * 0.01 / a)
    assert displacement_onset_time(t, x, 0.01) == pytest.approx(exact, abs=2e-7)
    assert np.isnan(displacement_onset_time(t, x, 10.0))
