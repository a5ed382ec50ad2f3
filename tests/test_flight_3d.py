"""3D flight (ballistics/flight3d.py) against an independent integration of the 3D point
mass, m dv/dt = m g − ½ρ C_D S |v| v, with scipy's adaptive Runge–Kutta and a ground event
y = h(x): landing points, times and velocities within 1e-6 relative, over level ground,
a bench edge (a 6 m drop) and paths that go backwards or along the row."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from conftest import block_3d
from rockblast.ballistics.flight3d import fly_3d, ground_in_plane, states_at_3d
from rockblast.ballistics.ground import GroundProfile
from rockblast.ballistics.trajectory import fly

G = 9.81
BENCH = GroundProfile(np.array([[0.0, 0.0], [8.0, 0.0], [8.0, -6.0], [80.0, -6.0]]))

LAUNCHES = [  # (x, y, z), (vx, vy, vz), k (1/m)
    ((1.0, 10.0, 0.5), (20.0, 8.0, 6.0), 0.02),  # over the edge, sideways
    ((2.0, 6.0, 0.0), (3.0, 12.0, -9.0), 0.05),  # mostly along the row, short of the edge
    ((5.0, 3.0, 1.0), (-6.0, 10.0, 2.0), 0.01),  # backwards
    ((3.0, 8.0, 0.2), (0.0, 5.0, 7.0), 0.03),  # exactly along the row
    ((0.5, 12.0, 0.0), (25.0, 2.0, 0.0), 0.0),  # in the section plane, no drag
]


def _reference(p, v, k, ground):
    def rhs(_t, s):
        w = s[3:]
        return np.concatenate([w, -0.5 * k * np.linalg.norm(w) * w - [0.0, G, 0.0]])

    def hit(_t, s):
        return s[1] - float(ground.height(np.array([s[0]]))[0])

    hit.terminal, hit.direction = True, -1
    # the event is found by its sign change over a step: short steps, or a step that jumps
    # the bench edge would miss a landing just short of it
    sol = solve_ivp(
        rhs,
        (0.0, 60.0),
        np.r_[p, v],
        events=hit,
        rtol=1e-12,
        atol=1e-12,
        method="DOP853",
        max_step=0.005,
    )
    return sol.t_events[0][0], sol.y_events[0][0]


@pytest.mark.parametrize("launch", LAUNCHES)
def test_landing_matches_a_3d_integration(launch):
    p, v, k = (np.asarray(a, float) for a in launch)
    got = fly_3d(p[None], v[None], k, ground=BENCH)
    t_ref, s_ref = _reference(p, v, float(k), BENCH)
    assert got.landing.landed[0]
    assert got.landing.t[0] == pytest.approx(t_ref, rel=1e-6)
    np.testing.assert_allclose(got.point[0], s_ref[:3], rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(got.velocity[0], s_ref[3:], rtol=1e-6, atol=1e-6)


def test_the_lateral_speed_shortens_the_throw_under_drag():
    """What the section alone (lateral speed dropped, the old 3D hand-off) gets wrong: with
    drag, a fragment also moving along the row lands nearer the face in x."""
    p, v, k = np.array([[1.0, 10.0, 0.0]]), np.array([[20.0, 8.0, 12.0]]), 0.05
    full = fly_3d(p, v, k, ground=BENCH).point[0, 0]
    section = fly(p[:, :2], v[:, :2], k=[k], ground=BENCH).x[0]
    assert full < section - 1.0


def test_states_on_the_path_match_a_3d_integration():
    p, v, k = np.array([1.0, 10.0, 0.5]), np.array([20.0, 8.0, 6.0]), 0.02
    t = np.array([0.3, 1.0, 1.5])
    got = states_at_3d(p[None], v[None], k, t, max_step=1e-3)[0]

    def rhs(_t, s):
        w = s[3:]
        return np.concatenate([w, -0.5 * k * np.linalg.norm(w) * w - [0.0, G, 0.0]])

    ref = solve_ivp(rhs, (0, t[-1]), np.r_[p, v], t_eval=t, rtol=1e-12, atol=1e-12).y.T
    np.testing.assert_allclose(got, ref, rtol=1e-7, atol=1e-7)


def test_the_profile_in_a_path_plane_is_the_stretched_bench():
    g = ground_in_plane(BENCH, 2.0, 0.5)  # ê_x = 0.5: s = 2(x − 2)
    np.testing.assert_allclose(g.height(np.array([0.0, 11.9, 12.1, 100.0])), [0, 0, -6, -6])
    back = ground_in_plane(BENCH, 10.0, -1.0)  # backwards from beyond the edge
    np.testing.assert_allclose(back.height(np.array([1.0, 1.9, 2.1])), [-6, -6, 0])
    assert ground_in_plane(BENCH, 10.0, 0.0).height(np.array([50.0]))[0] == -6.0


# --- the hand-off of a 3D snapshot keeps the along-row velocity -------------------------


def _scene_3d():
    """tests/test_pile.py's scene extruded two layers along z; the flying blocks also move
    along the row (v_z = 3, −4, 0 m/s)."""
    from test_pile import DX, scene

    x2, v2, m2 = scene()
    vz = np.zeros(len(x2))
    vz[np.isclose(v2[:, 0], 12.0)] = 3.0
    vz[np.isclose(v2[:, 0], 20.0)] = -4.0
    x = np.vstack([np.c_[x2, np.full(len(x2), z)] for z in (0.05, 0.15)])
    v = np.vstack([np.c_[v2, vz]] * 2)
    return x, v, np.r_[m2, m2], DX


def test_3d_hand_off_lands_in_plan_on_the_closed_form():
    from rockblast.analysis.fragments import identify_fragments
    from rockblast.analysis.handoff import hand_off

    x, v, m, dx = _scene_3d()
    f = identify_fragments(x, v, m, 2700.0, spacing=dx)
    out = hand_off(f, x, dx, reference=0.0, cd=0.0, pile="deposit", at_time=0.3)
    fl = out.flight
    assert fl.lateral is not None and fl.landing.landed.all() and fl.index.size == 3
    p, u = fl.lateral.start, fl.lateral.velocity
    t = (u[:, 1] + np.sqrt(u[:, 1] ** 2 + 2 * G * p[:, 1])) / G
    np.testing.assert_allclose(fl.time_of_flight, t, rtol=1e-12)
    np.testing.assert_allclose(fl.end[:, 0], p[:, 0] + u[:, 0] * t, rtol=1e-12)
    np.testing.assert_allclose(fl.lateral.z, p[:, 2] + u[:, 2] * t, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(fl.launch_speed, np.linalg.norm(u, axis=1), rtol=1e-14)
    s = out.summary()["flyrock"]
    assert s["max_lateral_m"] == pytest.approx(np.abs(u[:, 2] * t).max(), rel=1e-12)
    j = int(np.argmax(fl.launch_speed))
    assert s["at_time"]["fastest"]["distance_m"] == pytest.approx(p[j, 0] + u[j, 0] * 0.3)
    speed = np.linalg.norm(u[j] - [0.0, G * 0.3, 0.0])
    assert s["at_time"]["fastest"]["speed_m_s"] == pytest.approx(speed, rel=1e-9)


def test_3d_hand_off_with_drag_matches_the_3d_integration():
    from rockblast.analysis.fragments import identify_fragments
    from rockblast.analysis.handoff import drag_body, hand_off

    x, v, m, dx = _scene_3d()
    f = identify_fragments(x, v, m, 2700.0, spacing=dx)
    out = hand_off(f, x, dx, ground=BENCH, cd=0.8, pile="deposit")
    fl = out.flight
    mass, area = drag_body(f, fl.index, "sphere")
    k = 1.2 * 0.8 * area / mass
    for i in range(fl.index.size):
        t_ref, s_ref = _reference(fl.lateral.start[i], fl.lateral.velocity[i], k[i], BENCH)
        assert fl.time_of_flight[i] == pytest.approx(t_ref, rel=1e-6)
        np.testing.assert_allclose(
            [fl.end[i, 0], fl.end[i, 1], fl.lateral.z[i]], s_ref[:3], rtol=1e-6, atol=1e-6
        )


@pytest.mark.validation
def test_a_3d_blast_flies_its_rock_along_the_row(tmp_path):
    """A small 3D slice (a 100 mm hole on the mirror z = 0, borehole-pressure loading) run
    end to end: the flown rock lands on both sides of its launch along the row and the
    summary reports it (40 s with warm 3D kernels, several minutes cold)."""
    from rockblast.blast import run_blast
    from rockblast.design.load import design_from_dict

    run = {"end_time": "0.5 s", "handoff_time": "6 ms", "output_interval": "1 ms"}
    d = design_from_dict(
        block_3d(
            z="0 m",
            width="0.6 m",
            floor_in_front="3 m",
            bench_extra={"spacing": "1.2 m"},
            run={**run, "pile": "deposit"},
        )
    )
    s = run_blast(d, output=tmp_path / "run", report=False, loading="borehole_pressure")
    fly = s["flyrock"]
    assert fly["max_lateral_m"] > 1.0
    assert all("lateral_m" in row for row in fly["farthest"])
    assert s["fragments"]["landed"] == s["fragments"]["flown"] > 0


def test_a_3d_flight_file_redraws_the_3d_paths_and_its_plan(tmp_path):
    """flight.h5 of a 3D hand-off keeps the launch states in full: the report's paths,
    flown again from them, end where the hand-off landed them (not where a section flight
    with the lateral speed dropped would), and the plan figure is drawn."""
    from rockblast.analysis.fragments import identify_fragments
    from rockblast.analysis.handoff import hand_off
    from rockblast.report.data import load_flight, save_flight
    from rockblast.report.flight_figures import plot_landing_plan, trajectories

    x, v, m, dx = _scene_3d()
    f = identify_fragments(x, v, m, 2700.0, spacing=dx)
    ho = hand_off(f, x, dx, ground=BENCH, cd=0.8, pile="deposit")
    save_flight(tmp_path, ho, f, ground=BENCH, cd=0.8)
    fl = load_flight(tmp_path)
    paths = trajectories(fl["start_3d"], fl["velocity_3d"], fl["k"], fl["time_of_flight"])
    ends = np.array([p[-1] for p in paths])
    np.testing.assert_allclose(ends, ho.flight.end, rtol=1e-3, atol=1e-3)
    np.testing.assert_allclose(fl["end_z"], ho.flight.lateral.z, rtol=1e-14)
    out = tmp_path / "plan.png"
    plot_landing_plan(fl["end"], fl["end_z"], fl["mass"], fl["landed"], width=0.2, path=out)
    assert out.stat().st_size > 5000
