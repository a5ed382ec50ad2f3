"""Face clusters' computed paths fitted with the field trajectory method (analysis.face_fit)."""

from __future__ import annotations

import numpy as np
import pytest

from rockblast.analysis.face import ONSET_DISPLACEMENT
from rockblast.analysis.face_fit import (
    cluster_drag_factor,
    fit_cluster_track,
    video_window,
)
from rockblast.ballistics import model_path, states_at
from rockblast.ballistics.fitting import G
from rockblast.errors import InputError

DT = 5e-5  # the El Aljibe face monitors' interval (0.05 ms)
T = np.arange(0.0, 0.060 + DT / 2, DT)


def _launched(t1, speed, angle_deg, k, start=(-3.0, 7.5)):
    """A cluster at rest until t1, then flying the drag model from ``start``: (n, 2) track
    and the model's velocity at each time (zero before t1)."""
    a = np.radians(angle_deg)
    vz, vy = speed * np.cos(a), speed * np.sin(a)
    x = np.tile(np.asarray(start, float), (T.size, 1))
    v = np.zeros_like(x)
    after = T >= t1
    s = states_at(np.array([start]), np.array([[vz, vy]]), np.array([k]), T[after] - t1, g=G)[0]
    x[after], v[after] = s[:, :2], s[:, 2:4]
    if k == 0:  # model_path's closed form and the integrator agree (sanity of the generator)
        p = model_path(T[after] - t1, start[0], start[1], vz, vy, 0.0)[0]
        np.testing.assert_allclose(x[after], p, atol=1e-9)
    return x, v


def test_synthetic_track_with_drag_is_recovered():
    """A track made with the drag model (18 m/s, 12 deg, k = 0.02 1/m: 3 m/s² of drag, 50
    times a 0.4 m block's) launched at 2 ms is fitted from the first sample after the 10 mm
    onset; the fit must give the model's velocity at that sample to 1e-6 (speed) and
    1e-4 deg (angle). Held at k = 0 instead, the same fit misses by more than 1e-3."""
    k = 0.02
    x, v = _launched(0.002, 18.0, 12.0, k)
    f = fit_cluster_track(T, x, drag=k)
    i0 = int(np.searchsorted(T, f.t_start))
    want_speed = np.hypot(*v[i0])
    want_angle = np.degrees(np.arctan2(v[i0, 1], v[i0, 0]))
    assert f.speed == pytest.approx(want_speed, rel=1e-6)
    assert f.angle_deg == pytest.approx(want_angle, abs=1e-4)
    assert f.speed == pytest.approx(18.0, rel=2e-3)  # 0.6 ms of flight before the onset
    assert f.rms_residual < 1e-7 and f.drag_factor == k
    # the window is the samples at and after the onset, 0.5 mm/18 m/s after the launch
    assert T[i0 - 1] < 0.002 + ONSET_DISPLACEMENT / 18.0 <= T[i0] + 1e-9
    # read every video frame (2400 fps) from there to the end of the record
    assert f.points == int((T[-1] - T[i0]) * 2400 + 1e-6) + 1
    assert T[-1] - 1 / 2400 < f.t_end <= T[-1] + 1e-12
    wrong = fit_cluster_track(T, x, drag=0.0)
    assert abs(wrong.speed / want_speed - 1) > 1e-3


def test_fit_without_drag_is_the_least_squares_straight_line_speed():
    """With k = 0 the fit is linear: vz0 = Σ τ(z − z0)/Σ τ², vy0 = Σ τ(y − y0 + ½gτ²)/Σ τ².
    On a face-like ramp x = V(t' − τr(1 − e^(−t'/τr))) along 20 deg the fit equals that
    closed form to 1e-6 (every monitor sample taken, ``frame=None``) and lies below the
    final speed V (the push still rising)."""
    tp = np.clip(T - 0.001, 0.0, None)
    tau_r, speed, a = 0.008, 20.0, np.radians(20.0)
    s = speed * (tp - tau_r * (1 - np.exp(-tp / tau_r)))
    x = np.column_stack([-3.0 + s * np.cos(a), 7.5 + s * np.sin(a) - 0.5 * G * tp**2])
    f = fit_cluster_track(T, x, frame=None)
    w = video_window(T, x)
    assert f.points == w.stop - w.start
    tau = T[w] - T[w][0]
    dz, dy = x[w, 0] - x[w][0, 0], x[w, 1] - x[w][0, 1] + 0.5 * G * tau**2
    vz, vy = tau @ dz / (tau @ tau), tau @ dy / (tau @ tau)
    assert f.speed == pytest.approx(np.hypot(vz, vy), rel=1e-6)
    assert f.angle_deg == pytest.approx(np.degrees(np.arctan2(vy, vz)), abs=1e-5)
    assert f.speed < speed
    assert f.rms_residual > 1e-3  # a ramp is not a ballistic path
    framed = fit_cluster_track(T, x)  # the same track read at 2400 fps: nearly the same fit
    assert framed.speed == pytest.approx(f.speed, rel=2e-2)


def test_window_starts_at_the_displacement_onset():
    """x = ½a(t − t1)² after t1 moves 10 mm at t1 + √(2·0.01/a): the window's first sample
    is the first at or after it."""
    a, t1 = 900.0, 0.003
    x = np.zeros((T.size, 2))
    x[:, 0] = 0.5 * a * np.clip(T - t1, 0, None) ** 2
    w = video_window(T, x)
    onset = t1 + np.sqrt(2 * ONSET_DISPLACEMENT / a)
    assert T[w.start - 1] < onset <= T[w.start] + 1e-12 and w.stop == T.size


def test_cluster_that_never_moves_has_no_fit():
    x = np.tile([1.0, 2.0], (T.size, 1))
    x[:, 0] += 1e-3 * T / T[-1]  # 1 mm: below the onset displacement
    assert video_window(T, x) == slice(T.size, T.size)
    with pytest.raises(InputError) as err:
        fit_cluster_track(T, x)
    assert err.value.field == "track"
    with pytest.raises(InputError):
        fit_cluster_track(T, x[:, :1])
    moving = x + np.column_stack([T, 0 * T])
    with pytest.raises(InputError) as err:
        fit_cluster_track(T, moving, frame=0.0)
    assert err.value.field == "frame"


def test_drag_factor_of_a_block_is_three_rho_air_cd_over_two_rho_d():
    # k = ρ_air C_D (πd²/4)/(ρπd³/6) = 3 ρ_air C_D/(2 ρ d)
    assert cluster_drag_factor(0.4, 2714.0) == pytest.approx(3 * 1.2 * 0.8 / (2 * 2714 * 0.4))
    with pytest.raises(InputError):
        cluster_drag_factor(0.0, 2714.0)


def test_face_rows_carry_the_fit_and_the_report_shows_it():
    """A cluster launched at 18 m/s, 12 deg with the drag of a 0.4 m block (the example's
    clusters): the summary row's fit gives the model's velocity at the window's first frame
    (1e-6), the same speed as the plateau v0 within 0.5 % (a ballistic track is read alike
    both ways), and the report's face table prints it with its angle."""
    from pathlib import Path
    from types import SimpleNamespace

    from rockblast.blast.outcomes import face_results
    from rockblast.design import load_design
    from rockblast.report.markdown import _face, _face_table

    d = load_design(Path(__file__).resolve().parents[1] / "examples" / "el_aljibe.toml")
    k = cluster_drag_factor(0.4, 2714.0)
    x, v = _launched(0.002, 18.0, 12.0, k)
    h = np.column_stack([T, np.arange(T.size), x, v, np.ones(T.size)])
    case = SimpleNamespace(
        monitors={"fragment_2": SimpleNamespace(kind="cluster", ids=np.arange(7))},
        materials=[SimpleNamespace(name="el_aljibe_rock", density=2714.0)],
    )
    mons = [SimpleNamespace(name="fragment_2", history=lambda: h)]
    (row,) = face_results(d, case, mons)
    i0 = int(np.searchsorted(T, row["fit_start_ms"] * 1e-3 - 1e-12))
    assert row["fit_speed_m_s"] == pytest.approx(np.hypot(*v[i0]), rel=1e-6)
    assert row["fit_angle_deg"] == pytest.approx(np.degrees(np.arctan2(v[i0, 1], v[i0, 0])))
    assert row["fit_speed_m_s"] == pytest.approx(row["velocity_m_s"], rel=5e-3)
    assert row["fit_rms_m"] < 1e-7
    table = "\n".join(_face_table(_face({"face": [row]})))
    assert f"| {row['fit_speed_m_s']:.2f} ({row['fit_angle_deg']:+.1f}) |" in table
    assert "track fit m/s (angle °)" in table
