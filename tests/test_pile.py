"""Hand-off to flight, throw, flyrock and muck pile against closed forms."""

import math

import numpy as np
import pytest

from rockblast.analysis.fragments import identify_fragments
from rockblast.analysis.handoff import (
    BELOW,
    BENCH,
    FLOWN,
    SLOW,
    TOUCHING,
    drag_body,
    hand_off,
    hazard_distance,
    initial_centroids,
    select_for_flight,
    throw,
)
from rockblast.analysis.pile import pile_profile, pile_range, pile_slope
from rockblast.ballistics import GroundProfile
from rockblast.errors import InputError, InputErrors

G = 9.81
DX = 0.1


def lattice(nx, ny, origin, dx=DX):
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    return np.stack([i.ravel(), j.ravel()], axis=1) * dx + np.asarray(origin, float)


def scene():
    """A bench block at rest, a block touching it, a slow block and three flying blocks."""
    parts = [
        (lattice(20, 10, (-2.0, 0.05)), (0.0, 0.0)),  # bench (heaviest)
        (lattice(3, 3, (0.1, 0.3)), (8.0, 2.0)),  # a closed crack away
        (lattice(3, 3, (2.0, 0.5)), (0.2, 0.0)),  # slow
        (lattice(4, 3, (3.0, 2.0)), (12.0, 5.0)),
        (lattice(2, 2, (5.0, 4.0)), (20.0, 8.0)),
        (lattice(3, 2, (7.0, 1.0)), (9.0, -1.0)),
    ]
    x = np.vstack([p for p, _ in parts])
    v = np.vstack([np.tile(u, (len(p), 1)) for p, u in parts])
    mass = np.random.default_rng(0).uniform(20.0, 30.0, len(x))
    return x, v, mass


def test_selection_excludes_bench_touching_and_slow():
    x, v, m = scene()
    f = identify_fragments(x, v, m, 2700.0, spacing=DX)
    assert f.n == 6
    code = select_for_flight(f, x, DX, min_speed=1.0)
    assert code.tolist() == [BENCH, TOUCHING, SLOW, FLOWN, FLOWN, FLOWN]


def test_block_behind_a_closed_crack_still_touches_the_bench():
    """A lattice cut by one column of damaged particles: no bond crosses the column (2
    spacings > 1.5), but contact does (2 < 2.5), so the block and the fines stay."""
    x = lattice(11, 6, (0.0, 0.0))
    damage = np.where(np.isclose(x[:, 0], 0.3), 1.0, 0.0)
    v = np.where(x[:, :1] < 0.35, 5.0, 0.0) * np.array([1.0, 0.0])
    f = identify_fragments(x, v, 1.0, 1.0, damage, spacing=DX)
    code = select_for_flight(f, x, DX)
    big = f.count > 1
    assert sorted(f.count[big]) == [18, 42]
    assert np.all(code[f.count == 42] == BENCH)
    assert np.all(code[~(f.count == 42)] == TOUCHING)  # the left block and the six fines
    x[x[:, 0] < 0.35, 0] -= 0.2  # the crack opens by two spacings
    f = identify_fragments(x, v, 1.0, 1.0, damage, spacing=DX)
    code = select_for_flight(f, x, DX)
    assert np.all(code[f.count == 18] == FLOWN)
    below = select_for_flight(f, x, DX, ground=GroundProfile.flat(1.0))
    assert np.all(below[f.count == 18] == BELOW)


def test_drag_free_hand_off_lands_on_the_parabola_and_conserves_mass():
    x, v, m = scene()
    f = identify_fragments(x, v, m, 2700.0, spacing=DX)
    out = hand_off(
        f, x, DX, GroundProfile.flat(0.0), reference=0.0, cd=0.0, bin_width=0.25, pile="deposit"
    )
    fl = out.flight
    assert fl.index.tolist() == [3, 4, 5] and fl.landing.landed.all()
    x0, y0 = f.centroid[fl.index].T
    vx, vy = f.velocity[fl.index].T
    t = (vy + np.sqrt(vy**2 + 2 * G * y0)) / G  # y0 + vy t − g t²/2 = 0
    assert fl.time_of_flight == pytest.approx(t, rel=1e-12)
    assert fl.end[:, 0] == pytest.approx(x0 + vx * t, rel=1e-12)
    assert fl.end[:, 1] == pytest.approx(0.0, abs=1e-9)
    # mass: landed = flown fragments = their particles' masses; all fragments = all particles
    rows = np.concatenate([f.rows(k) for k in fl.index])
    assert fl.mass.sum() == pytest.approx(m[rows].sum(), rel=1e-14)
    assert f.mass.sum() == pytest.approx(m.sum(), rel=1e-14)
    # pile holds the flown area; flyrock is the farthest landing, from the reference
    assert out.pile.area == pytest.approx(fl.volume.sum(), rel=1e-12)
    far = np.argmax(x0 + vx * t)
    assert out.flyrock.max_distance == pytest.approx((x0 + vx * t)[far])
    assert out.flyrock.index[0] == fl.index[far]
    assert set(out.flyrock.ids[0]) == set(f.members(fl.index[far]))
    assert s_far(out) == len(f.members(fl.index[far]))
    assert out.flyrock.max_speed == pytest.approx(np.hypot(vx, vy).max())
    assert out.hazard_distance == pytest.approx(2.0 * out.flyrock.max_distance)
    s = out.summary()
    assert s["flyrock"]["max_distance_m"] == out.flyrock.max_distance
    assert s["throw_m"] == pytest.approx((fl.mass @ (x0 + vx * t) - fl.mass @ x0) / fl.mass.sum())
    assert set(s["pile"]) >= {"range_m", "slope_deg"}


def test_drag_shortens_flight_and_body_choices():
    x, v, m = scene()
    f = identify_fragments(x, v, m, 2700.0, spacing=DX)
    free = hand_off(f, x, DX, cd=0.0, pile="deposit").flight.end[:, 0]
    drag = hand_off(f, x, DX, cd=1.0, pile="deposit").flight.end[:, 0]
    assert np.all(drag < free)
    k = np.array([3, 4])
    rho, d = f.mass[k] / f.volume[k], f.size[k]
    ms, ss = drag_body(f, k, "sphere")
    assert 1.2 * ss / ms == pytest.approx(3 * 1.2 / (2 * rho * d))  # k/C_D for a sphere
    mp, sp = drag_body(f, k, "prism")
    assert 1.2 * sp / mp == pytest.approx(4 * 1.2 / (math.pi * rho * d))


def test_throw_of_a_known_translation_is_exact():
    rng = np.random.default_rng(4)
    m = rng.uniform(1, 5, 50)
    start = rng.normal(size=(50, 2))
    assert throw(m, start, start + [3.25, -1.5]) == pytest.approx([3.25, -1.5], abs=1e-12)
    # unequal moves: displacement of the centre of mass
    end = start + np.outer(np.arange(50), [1.0, 0.0])
    assert throw(m, start, end)[0] == pytest.approx(m @ np.arange(50) / m.sum())
    x0 = start + 10.0
    f = identify_fragments(start, np.zeros_like(start), m, 1.0, spacing=100.0)
    assert initial_centroids(f, x0, m)[0] == pytest.approx(m @ x0 / m.sum())


def s_far(out):
    return out.summary()["flyrock"]["farthest"][0]["particles"]


def triangle(x, top, left, peak, right):
    return np.interp(x, [left, peak, right], [0.0, top, 0.0])


def test_triangular_pile_gives_back_slope_and_range():
    """Bin-wide deposits holding the exact area of a triangle over each bin: bin heights
    are the triangle's bin averages, exact on its straight flanks."""
    top, left, peak, right, w = 6.0, 2.0, 8.0, 20.0, 0.5
    edges = np.arange(0.0, 24.0 + w / 2, w)
    fine = np.linspace(0, 24, 48001)
    cum = np.concatenate(
        [
            [0],
            np.cumsum(
                np.diff(fine)
                * 0.5
                * (
                    triangle(fine[1:], top, left, peak, right)
                    + triangle(fine[:-1], top, left, peak, right)
                )
            ),
        ]
    )
    area = np.diff(np.interp(edges, fine, cum))
    prof = pile_profile(
        0.5 * (edges[1:] + edges[:-1]), area, w, width=np.full(area.size, w), x_range=(0.0, 24.0)
    )
    assert prof.area == pytest.approx(area.sum(), rel=1e-12)
    sl = pile_slope(prof)
    assert sl.angle_deg == pytest.approx(math.degrees(math.atan(top / (right - peak))), abs=1e-6)
    assert sl.slope < 0 and sl.r2 == pytest.approx(1.0)
    back = pile_slope(prof, direction=-1.0)  # the back face, towards −x
    assert back.angle_deg == pytest.approx(math.degrees(math.atan(top / (peak - left))), abs=1e-6)
    thr = 0.3  # crossing within the straight flank: x = right − thr (right − peak)/top
    assert pile_range(prof, thr, reference=1.0) == pytest.approx(
        right - thr * (right - peak) / top - 1.0, abs=1e-6
    )
    assert pile_range(prof, 2 * top) == 0.0


def test_spread_deposits_match_brute_force_overlaps():
    rng = np.random.default_rng(8)
    x = rng.uniform(0, 10, 200)
    a = rng.uniform(0.1, 1.0, 200)
    w = np.where(rng.random(200) < 0.2, 0.0, rng.uniform(0.05, 2.0, 200))
    prof = pile_profile(x, a, 0.3, width=w, x_range=(-2.0, 13.0), bulking=1.4)
    e = prof.edges
    ref = np.zeros(e.size - 1)
    for xi, ai, wi in zip(x, a, w, strict=True):
        if wi == 0:
            ref[np.searchsorted(e, xi, side="right") - 1] += ai
        else:
            lo, hi = xi - wi / 2, xi + wi / 2
            ref += ai * np.clip(np.minimum(e[1:], hi) - np.maximum(e[:-1], lo), 0, None) / wi
    assert prof.height == pytest.approx(1.4 * ref / 0.3, rel=1e-9, abs=1e-12)
    assert prof.area == pytest.approx(1.4 * a.sum(), rel=1e-12)


def test_pile_on_sloping_ground_and_hazard_factor():
    ground = GroundProfile([[0.0, 0.0], [10.0, -5.0]])
    prof = pile_profile([2.0, 4.0], [1.0, 1.0], 1.0, x_range=(0.0, 6.0), ground=ground)
    assert prof.ground == pytest.approx(-0.5 * prof.x)
    assert prof.surface == pytest.approx(prof.ground + prof.height)
    assert hazard_distance(100.0, 1.5) == 150.0
    with pytest.raises(ValueError):
        hazard_distance(100.0, 0.5)


def test_mass_percentiles_ignore_one_stray_fragment():
    from rockblast.analysis.pile import mass_percentiles

    d = np.arange(1.0, 101.0)  # 100 equal masses at 1..100 m
    p50, p90 = mass_percentiles(d, 1.0, (0.5, 0.9))
    assert p50 == pytest.approx(50.5) and p90 == pytest.approx(90.5)  # midpoint rule
    stray = mass_percentiles(np.append(d, 900.0), np.append(np.ones(100), 0.01), (0.99,))[0]
    assert stray == pytest.approx(mass_percentiles(d, 1.0, (0.99,))[0], abs=0.05)


def test_collide_pile_settles_all_broken_rock_on_the_ground():
    x, v, m = scene()
    f = identify_fragments(x, v, m, 2700.0, spacing=DX)
    out = hand_off(f, x, DX, GroundProfile.flat(0.0), reference=0.0, cd=0.0, bin_width=0.25)
    rest = out.rest
    broken = np.flatnonzero(out.reason != BENCH)
    assert sorted(rest.index.tolist()) == broken.tolist()  # the rock that never flew too
    assert rest.mass.sum() == pytest.approx(f.mass[broken].sum(), rel=1e-14)
    assert rest.settle.settled
    # resting on the floor (y >= r up to the contact overlap) and in front of the bench
    assert np.all(rest.x[:, 1] >= rest.radius * (1 - 0.05))
    s = out.summary()["pile"]
    assert s["model"] == "collide" and s["dem"]["fragments"] == broken.size
    e = s["extent_m"]
    assert e["p50"] <= e["p90"] <= e["p99"] <= s["farthest_fragment_m"] + 1e-12
    # the flown fragments end beyond their first touchdown or at it, never behind the bench
    assert np.all(rest.x[:, 0] > -0.05)


def test_unknown_pile_model_names_the_field():
    x, v, m = scene()
    f = identify_fragments(x, v, m, 2700.0, spacing=DX)
    with pytest.raises(InputError, match="pile"):
        hand_off(f, x, DX, pile="drawn")


def test_flyrock_at_time_follows_the_parabola_until_landing():
    x, v, m = scene()
    f = identify_fragments(x, v, m, 2700.0, spacing=DX)
    out = hand_off(f, x, DX, cd=0.0, pile="deposit", at_time=0.3)
    fl, a = out.flight, out.at_time
    j = int(np.argmax(fl.launch_speed))
    p, u = fl.start[j], fl.velocity[j]
    xt, yt = p[0] + u[0] * 0.3, p[1] + u[1] * 0.3 - 0.5 * G * 0.3**2
    assert not a["fastest"]["landed"] and fl.landing.t[j] > 0.3
    assert a["fastest"]["distance_m"] == pytest.approx(xt, rel=1e-9)
    assert a["fastest"]["height_m"] == pytest.approx(yt, rel=1e-9)
    assert a["fastest"]["speed_m_s"] == pytest.approx(math.hypot(u[0], u[1] - G * 0.3), rel=1e-9)


def test_run_pile_and_flyrock_time_fields_are_validated():
    import tomllib
    from pathlib import Path

    from rockblast.design.model import Design

    root = Path(__file__).resolve().parents[1]
    doc = tomllib.loads((root / "examples" / "mong_son.toml").read_text())
    d = Design.model_validate(doc)
    assert d.run.pile == "deposit" and d.run.flyrock_time == pytest.approx(1.5)
    doc["run"]["pile"] = "collide"
    assert Design.model_validate(doc).run.pile == "collide"
    doc["run"]["pile"] = "drawn"
    with pytest.raises(InputErrors, match="run.pile") as err:
        Design.model_validate(doc)
    assert [e.field for e in err.value.errors] == ["run.pile"]
