"""Case assembly from the El Aljibe design: masses, geometry, bands, boundaries, monitors."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from rockblast.assembly import EXPLOSIVE, ROCK, STEMMING, build_case
from rockblast.design import design_from_dict, load_design, read_toml
from rockblast.design import geometry as geo
from rockblast.errors import InputError
from rockblast.sph.state import FIXED, VISCOUS

ROOT = Path(__file__).resolve().parents[1]
EL_ALJIBE = ROOT / "examples" / "el_aljibe.toml"
RHO_ROCK, RHO_EMULSION, RHO_STEMMING = 2714.0, 1177.5, 1650.0  # published-cases.md §1


@pytest.fixture(scope="module")
def quick():
    data = read_toml(EL_ALJIBE)
    # the literal slot, stemming included (the example's row section is tested elsewhere)
    data["bench"]["stemming_section"] = "slot"
    design = design_from_dict(data)
    t0 = time.perf_counter()
    # the literal slot charge (the example's equivalent-energy dilution is tested elsewhere)
    case = build_case(design, "graded", charge_scaling="slot")
    return case, time.perf_counter() - t0


def _axis_coords(hole, x):
    """(u along the hole from the collar, w across) from the design's own direction."""
    i = math.radians(hole.inclination)
    d = np.array([math.sin(i), -math.cos(i)])
    r = x - np.asarray(hole.collar)
    return r @ d, r @ np.array([-d[1], d[0]])


def test_quick_builds_fast_and_counts(quick):
    case, seconds = quick
    assert seconds < 10.0
    n = case.state.n
    # rough count from the design: area / s^2 plus the refined core of the hole
    area = abs(geo.polygon_area(case.design.rock_outline()))
    assert 0.9 * area / 0.1**2 < n < 1.3 * area / 0.1**2
    desc = case.describe()
    assert desc["particles"] == n == sum(desc["materials"].values())
    assert desc["memory_mb"]["state_mb"] == pytest.approx(case.state.nbytes() / 1e6)


def test_rock_mass_is_outline_area_minus_hole(quick):
    case, _ = quick
    st, d = case.state, case.design
    hole = d.holes[0]
    area = abs(geo.polygon_area(d.rock_outline())) - hole.diameter * hole.length
    rock = case.role == ROCK
    # centre sampling of the unaligned face and hole-lattice edges: a statistical error
    # of about s^2 per sqrt(boundary cells); the hole alone is 1.15 m^2
    perimeter = 12.8 + 2 * (hole.length + 1.0)
    tol = case.base_spacing**2 * math.sqrt(perimeter / case.base_spacing)
    assert st.mass[rock].sum() == pytest.approx(RHO_ROCK * area, abs=RHO_ROCK * tol)
    assert np.all(st.rho[rock] == RHO_ROCK)


def test_slot_holds_rho_d_L(quick):
    case, _ = quick
    st, hole = case.state, case.design.holes[0]
    exp = case.role == EXPLOSIVE
    assert st.mass[exp].sum() == pytest.approx(RHO_EMULSION * 0.089 * 10.4, rel=5e-3)
    stem = case.role == STEMMING
    assert st.mass[stem].sum() == pytest.approx(RHO_STEMMING * 0.089 * 2.5, rel=5e-3)
    # explosive e = E0/rho0 (detonation energy per mass), rock unstressed at rest
    assert np.allclose(st.e[exp], 2.757e9 / RHO_EMULSION)
    u, w = _axis_coords(hole, st.x[exp])
    assert np.all(np.abs(w) < 0.0445) and np.all((u > 2.5) & (u < 12.9))
    assert np.unique(np.round(w, 6)).size == 3  # 89 mm / 30 mm: three columns


def test_particles_inside_outline_and_materials(quick):
    case, _ = quick
    st, d = case.state, case.design
    rock = case.role == ROCK
    assert np.all(d.in_rock(st.x[rock], tol=0.0))
    assert np.all(d.in_rock(st.x, tol=0.5 * case.spacings[0]))
    names = np.array(case.material_names)[st.mat[rock]]
    assert np.all(names == d.rock_material_at(st.x[rock]))
    u, w = _axis_coords(d.holes[0], st.x[rock])
    assert not np.any((np.abs(w) < 0.0445) & (u > 0) & (u < 12.9))  # hole removed


def test_graded_bands(quick):
    case, _ = quick
    st = case.state
    s = st.h / case.options["h_factor"]
    ref = case.design.at_resolution("graded").resolution.refinement
    assert case.spacings == pytest.approx([0.03, 0.045, 0.0675])
    assert np.all(np.diff(case.spacings + [case.base_spacing]) > 0)
    assert np.max(np.array(case.spacings[1:] + [0.1]) / case.spacings) <= ref.growth + 1e-12
    # within the refinement radius of the charge axis: the fine spacing
    hole = case.design.holes[0]
    u, w = _axis_coords(hole, st.x)
    near = (np.abs(w) < ref.radius) & (u > 0) & (u < hole.length)
    assert np.all(s[near] == pytest.approx(0.03))
    # no two particles closer than half the finer spacing of the pair
    tree = cKDTree(st.x)
    pairs = tree.query_pairs(0.06, output_type="ndarray")
    dist = np.linalg.norm(st.x[pairs[:, 0]] - st.x[pairs[:, 1]], axis=1)
    finer = np.minimum(s[pairs[:, 0]], s[pairs[:, 1]])
    assert np.min(dist / finer) >= 0.5
    # neighbours whose cells overlap (closer than the mean of their spacings) differ by at
    # most the growth factor: no band is skipped
    pairs = tree.query_pairs(0.1, output_type="ndarray")
    sa, sb = s[pairs[:, 0]], s[pairs[:, 1]]
    dist = np.linalg.norm(st.x[pairs[:, 0]] - st.x[pairs[:, 1]], axis=1)
    touch = dist < 0.55 * (sa + sb)
    ratio = np.maximum(sa, sb)[touch] / np.minimum(sa, sb)[touch]
    assert np.max(ratio) <= ref.growth + 1e-9 and np.any(ratio > 1.0)
    # no gap wider than the coarser spacing: any rock point has a particle within it
    rng = np.random.default_rng(3)
    lo, hi = case.design.domain_box()
    p = lo + (hi - lo) * rng.random((100000, 2))
    p = p[
        case.design.in_rock(p, tol=0.0)
        & (geo.polygon_boundary_distance(p, case.design.rock_outline()) > 0.1)
    ]
    dn, idx = tree.query(p, k=8)
    assert np.max(dn[:, 0] / s[idx].max(axis=1)) < 1.0


def test_monitors_on_face_at_height(quick):
    case, _ = quick
    st = case.state
    face_line = np.asarray(case.design.bench.face, float)
    for m in (m for m in case.design.monitors if m.kind == "cluster"):  # not the gauges
        ms = case.monitors[m.name]
        x = st.x[ms.ids]
        assert ms.ids.size >= 1 and np.all(case.role[ms.ids] == ROCK)
        # the face point at that height, interpolated on the face polyline by hand
        centre = np.array(
            [np.interp(m.face_height, face_line[:, 1], face_line[:, 0]), m.face_height]
        )
        assert np.allclose(ms.points[0], centre)
        r = np.linalg.norm(x - centre, axis=1)
        assert np.all(r <= m.radius) if not ms.widened else r.size == 1
        # they sit at the face: no deeper than the cluster's radius
        face = geo.polyline_distance(x, case.design.bench.face)
        assert np.all(face <= m.radius)


def test_boundary_layers_on_requested_edges(quick):
    case, _ = quick
    st, d = case.state, case.design
    lo, hi = d.domain_box()
    assert set(case.edges) == {"back", "bottom"}
    visc = (st.flags & VISCOUS) != 0
    on_back = st.x[:, 0] < lo[0] + 0.06  # first layer centres at ~s/2, next at ~1.5 s
    on_bottom = st.x[:, 1] < lo[1] + 0.06
    assert np.array_equal(visc, on_back | on_bottom)
    assert not np.any(st.flags & FIXED)
    assert np.allclose(np.linalg.norm(st.bnormal[visc], axis=1), 1.0)
    back, bottom = case.edges["back"], case.edges["bottom"]
    assert np.allclose(back.normal, [-1.0, 0.0]) and np.allclose(bottom.normal, [0.0, -1.0])
    assert back.length.sum() == pytest.approx(11.0 + 11.6, rel=1e-12)
    assert bottom.length.sum() == pytest.approx(hi[0] - lo[0], rel=1e-12)
    corner = np.intersect1d(back.particles, bottom.particles)
    assert corner.size == 1
    # one dashpot with normal ∝ Σ A_i n_i and area |Σ A_i n_i|
    a_back = back.length[back.particles == corner[0]][0]
    a_bottom = bottom.length[bottom.particles == corner[0]][0]
    v = np.array([-a_back, -a_bottom])
    assert np.allclose(st.bnormal[corner[0]], v / np.linalg.norm(v))
    assert st.barea[corner[0]] == pytest.approx(np.linalg.norm(v))
    assert np.allclose(
        st.barea[back.particles[back.particles != corner[0]]],
        back.length[back.particles != corner[0]],
    )
    assert case.config.gravity == (0.0, -9.81)
    assert case.config.symmetry == [] and case.config.ground is None


def test_fixed_and_symmetry_edges():
    design = load_design(EL_ALJIBE, preset="graded")
    b = design.boundaries.model_copy(
        update={
            "back": design.boundaries.back.model_copy(update={"kind": "fixed"}),
            "bottom": design.boundaries.bottom.model_copy(update={"kind": "symmetry"}),
        }
    )
    case = build_case(design.model_copy(update={"boundaries": b}))
    st = case.state
    lo, _ = design.domain_box()
    fixed = (st.flags & FIXED) != 0
    assert np.array_equal(fixed, st.x[:, 0] < lo[0] + 3 * 0.1)  # 3 layers >= 2h
    assert not np.any(st.flags & VISCOUS)
    assert case.config.symmetry == [(1, -11.0)]


def test_unresolved_hole_message():
    design = load_design(EL_ALJIBE)
    res = design.resolution.model_copy(
        update={
            "spacing": 0.2,
            "refinement": design.resolution.presets["graded"].refinement.model_copy(
                update={"spacing": 0.04}
            ),
        }
    )
    coarse = design.model_copy(update={"resolution": res})
    with pytest.raises(InputError) as err:
        build_case(coarse)
    assert err.value.field == "resolution.refinement.spacing"
    assert "35.6 mm" in err.value.reason  # 89 mm / 2.5
    case = build_case(coarse, loading="borehole_pressure")
    assert not np.any(case.role == EXPLOSIVE)
