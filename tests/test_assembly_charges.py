"""Charges of built cases: several holes with delays, lighting along the columns, decks,
decoupling, charge scaling, borehole-pressure walls, the bundled multi-hole examples."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import cKDTree

from conftest import block_3d
from rockblast.assembly import AIR, EXPLOSIVE, ROCK, STEMMING, build_case
from rockblast.assembly.charges import column_lighting, dilution_factor, explosive_variant
from rockblast.design import Segment, design_from_dict, load_design
from rockblast.design import geometry as geo
from rockblast.errors import InputError, InputErrors
from rockblast.materials.library import get_material
from rockblast.units import parse_quantity

ROOT = Path(__file__).resolve().parents[1]
D_EMULSION, D_ANFO = 5448.0, 4200.0  # VOD, published-cases.md §1 and §5
RHO_EMULSION, RHO_ANFO, RHO_AIR = 1177.5, 931.0, 1.225


def two_hole(**over):
    """Front hole inclined 10°, bottom primer, t = 0; back hole vertical, two touching
    decks (ANFO over emulsion) below an air deck, primers at 3 m (25 ms) and 6 m (30 ms)."""
    d = {
        "name": "two",
        "dimension": 2,
        "bench": {
            "height": "6 m",
            "face_angle": "80 deg",
            "floor_in_front": "2 m",
            "rock_behind": "6 m",
            "rock_below": "2 m",
            "spacing": "3 m",
            "charge_scaling": "slot",  # these tests check the slot's own masses
        },
        "rock": {
            "material": "el_aljibe_rock",
            "layers": [{"material": "mong_son_limestone", "bottom": "-2 m", "top": "1 m"}],
        },
        "holes": [
            {
                "name": "front",
                "collar": ["-3.0 m", "6 m"],
                "inclination": "10 deg",
                "diameter": "100 mm",
                "length": "6.5 m",
                "delay": "0 ms",
                "charge": {"explosive": "el_aljibe_emulsion", "length": "4 m"},
                "stemming": {"material": "el_aljibe_stemming", "length": "1.5 m"},
            },
            {
                "name": "back",
                "collar": ["-5.5 m", "6 m"],
                "diameter": "100 mm",
                "length": "6.5 m",
                "delay": "25 ms",
                "charge": {
                    "explosive": "mong_son_anfo",
                    "decks": [
                        {"from": "2.5 m", "to": "4.0 m"},
                        {"from": "4.0 m", "to": "6.5 m", "explosive": "el_aljibe_emulsion"},
                    ],
                },
                "stemming": {"material": "el_aljibe_stemming", "length": "1.5 m"},
                "air_decks": [{"from": "1.5 m", "to": "2.5 m"}],
                "primers": [{"depth": "3.0 m"}, {"depth": "6.0 m", "delay": "30 ms"}],
            },
        ],
        "timing": {"scatter": "1 ms", "seed": 7},
        "resolution": {
            "spacing": "200 mm",
            "refinement": {"spacing": "40 mm", "radius": "0.3 m", "growth": 1.5},
        },
        "run": {"end_time": "50 ms", "output_interval": "1 ms"},
        "monitors": [{"kind": "point", "name": "p", "position": ["-6.5 m", "0 m"]}],
    }
    d.update(over)
    return design_from_dict(d)


@pytest.fixture(scope="module")
def two():
    return build_case(two_hole())


def _u(hole, x):
    d = hole.direction()
    return (x - np.asarray(hole.collar)) @ d


def test_each_hole_lit_from_its_own_primers(two):
    case = two
    st, d = case.state, case.design
    fire = d.firing_times()
    assert np.all(fire != d.primer_positions()["delay"])  # the scatter was drawn
    front, back = d.holes
    sel = (case.role == EXPLOSIVE) & (case.hole == 0)
    u = _u(front, st.x[sel])
    assert np.allclose(st.t_light[sel], fire[0] + (6.5 - u) / D_EMULSION, rtol=0, atol=1e-12)
    sel = (case.role == EXPLOSIVE) & (case.hole == 1)
    u = _u(back, st.x[sel])

    def tau(z):  # travel time from the column top (2.5 m): ANFO to 4 m, then emulsion
        return (np.minimum(z, 4.0) - 2.5) / D_ANFO + np.maximum(z - 4.0, 0.0) / D_EMULSION

    expect = np.minimum(fire[1] + np.abs(tau(u) - tau(3.0)), fire[2] + np.abs(tau(u) - tau(6.0)))
    assert np.allclose(st.t_light[sel], expect, rtol=0, atol=1e-12)
    assert np.all(np.isinf(st.t_light[case.role != EXPLOSIVE]))


def test_decks_air_and_stemming_masses(two):
    case = two
    st = case.state
    names = np.array(case.material_names)[st.mat]
    back = case.hole == 1
    anfo = back & (names == "mong_son_anfo")
    emul = back & (names == "el_aljibe_emulsion")
    assert st.mass[anfo].sum() == pytest.approx(RHO_ANFO * 0.1 * 1.5, rel=1e-9)
    assert st.mass[emul].sum() == pytest.approx(RHO_EMULSION * 0.1 * 2.5, rel=1e-9)
    air = back & (case.role == AIR)
    assert st.mass[air].sum() == pytest.approx(RHO_AIR * 0.1 * 1.0, rel=1e-9)
    assert np.allclose(st.e[air], 206725.86)  # the library's e0 (about 0.1 MPa)
    for i in (0, 1):
        stem = (case.hole == i) & (case.role == STEMMING)
        assert st.mass[stem].sum() == pytest.approx(1650.0 * 0.1 * 1.5, rel=1e-9)


def test_layer_materials(two):
    case = two
    st = case.state
    rock = case.role == ROCK
    names = np.array(case.material_names)[st.mat[rock]]
    y = st.x[rock, 1]
    in_layer = (y >= -2.0) & (y < 1.0)
    assert np.all(names[in_layer] == "mong_son_limestone")
    assert np.all(names[~in_layer] == "el_aljibe_rock")
    assert np.all(st.rho[rock][in_layer] == 2720.0)


def test_column_lighting_two_primers_analytic():
    seg = [Segment("explosive", "x", 1.0, 3.0, 0.1, np.zeros(2), np.zeros(2))]
    t, unlit = column_lighting(seg, {0: 2000.0}, [1.0, 2.0, 2.5, 3.0], [1.0, 3.0], [0.0, 1e-4])
    assert unlit == []
    # from the top primer: z/2000; from the bottom one: 1e-4 + (3 - z)/2000
    assert np.allclose(t, [0.0, 5e-4, 3.5e-4, 1e-4])
    seg2 = seg + [
        Segment("stemming", "s", 3.0, 3.5, 0.1, np.zeros(2), np.zeros(2)),
        Segment("explosive", "x", 3.5, 4.0, 0.1, np.zeros(2), np.zeros(2)),
    ]
    t, unlit = column_lighting(seg2, {0: 2000.0, 2: 2000.0}, [3.7], [1.0], [0.0])
    assert unlit == [1] and np.isinf(t[0])  # the deck beyond the stemming is not lit


def test_equivalent_energy_scaling():
    design = two_hole()
    case = build_case(design, charge_scaling="equivalent_energy")
    st = case.state
    f = math.pi * 0.1 / (4 * 3.0)
    assert dilution_factor(0.1, 3.0) == pytest.approx(f)
    front = (case.role == EXPLOSIVE) & (case.hole == 0)
    # the section now holds the real charge per metre of thickness: rho pi d^2 / (4 S) L
    assert st.mass[front].sum() == pytest.approx(RHO_EMULSION * math.pi * 0.01 / 12 * 4.0)
    assert np.allclose(st.rho[front], f * RHO_EMULSION)
    assert np.allclose(st.e[front], 2.757e9 / RHO_EMULSION)  # per mass unchanged
    m = case.materials[int(st.mat[front][0])]
    assert "energy" in m.name and m.burn.D == D_EMULSION


def _jwl(e, V, rho0, e_mass):
    """p = A(1 − ω/(R1V))e^(−R1V) + B(1 − ω/(R2V))e^(−R2V) + ωE/V, E = ρ0 e (physics.md)."""
    E = rho0 * e_mass
    return (
        e.A * (1 - e.omega / (e.R1 * V)) * np.exp(-e.R1 * V)
        + e.B * (1 - e.omega / (e.R2 * V)) * np.exp(-e.R2 * V)
        + e.omega * E / V
    )


def test_explosive_variant_pressure_scales_with_factor():
    base = get_material("el_aljibe_emulsion")
    f = 0.07
    v = explosive_variant(base, factor=f)
    V = np.array([0.8, 1.0, 2.0, 7.0])
    e_mass = base.eos.E0 / base.eos.rho0
    p0 = _jwl(base.eos, V, base.eos.rho0, e_mass)
    p1 = _jwl(v.eos, V, v.eos.rho0, e_mass)
    assert np.allclose(p1, f * p0, rtol=1e-12)
    assert v.burn.P_CJ / (v.density * v.burn.D**2) == pytest.approx(
        base.burn.P_CJ / (base.density * base.burn.D**2)
    )
    assert explosive_variant(base) is base
    # a density override keeps the specific energy: pressures and E0 scale with ρ/ρ_lib,
    # the detonation velocity (CJ tangency of the scaled JWL) is unchanged
    dense = explosive_variant(base, density=1250.0)
    k = 1250.0 / base.density
    assert dense.density == 1250.0 and dense.eos.rho0 == pytest.approx(1250.0, rel=1e-12)
    assert dense.eos.A == pytest.approx(k * base.eos.A, rel=1e-12)
    assert dense.eos.E0 / dense.eos.rho0 == pytest.approx(e_mass, rel=1e-12)
    assert dense.burn.D == base.burn.D
    assert dense.burn.P_CJ == pytest.approx(k * base.burn.P_CJ, rel=1e-12)
    assert np.allclose(_jwl(dense.eos, V, dense.eos.rho0, e_mass), k * p0, rtol=1e-12)


def test_borehole_pressure_walls():
    case = build_case(two_hole(), loading="borehole_pressure")
    st, w = case.state, case.wall
    assert not np.any(case.role == EXPLOSIVE)
    assert np.allclose(np.linalg.norm(w.normal, axis=1), 1.0)
    d = 0.1
    front = w.hole == 0
    # slot walls: two sides of the 4 m column and the rock below (d); above it the hole is
    # left empty between the stemming (to 1.5 m) and the charge (from 2.5 m): no wall
    assert w.area[front].sum() == pytest.approx(2 * 4.0 + d, rel=1e-9)
    assert w.cavity_volume[0] == pytest.approx(d * 4.0) and w.charge_volume[0] == pytest.approx(
        d * 4.0
    )
    hole = case.design.holes[0]
    x = st.x[w.particle[front]]
    u = _u(hole, x)
    axis_pt = np.asarray(hole.collar) + u[:, None] * hole.direction()
    side = np.abs(w.normal[front] @ hole.direction()) < 1e-9
    out = np.einsum("ij,ij->i", x[side] - axis_pt[side], w.normal[front][side])
    assert np.all(out > 0.0)  # normals point from the cavity into the wall
    assert np.all((w.depth[front] >= 2.5 - 1e-9) & (w.depth[front] <= 6.5 + 1e-9))
    assert np.allclose(
        w.t_light[front],
        case.design.firing_times()[0] + (6.5 - np.clip(w.depth[front], 2.5, 6.5)) / D_EMULSION,
    )
    # back hole: the air deck (1.5-2.5 m) belongs to the cavity with the decks below it
    # (build/wall.py), so the 5 m cavity is bounded by its two sides, the stemming above
    # and the rock below; its volume counts the deck, the charge volume does not
    back = w.hole == 1
    assert w.area[back].sum() == pytest.approx(2 * 5.0 + 2 * d, rel=1e-9)
    assert w.cavity_volume[1] == pytest.approx(d * 5.0)
    assert w.charge_volume[1] == pytest.approx(d * 4.0)
    top = w.normal[back] @ case.design.holes[1].direction() < -0.5
    assert np.all(case.role[w.particle[back][top]] == STEMMING)
    assert w.area[back][top].sum() == pytest.approx(d)


@pytest.mark.parametrize("name", ["kalatongke_section", "mong_son"])
def test_bundled_multi_hole_examples(name):
    # the examples' quick presets load the hole wall; the explicit charge needs a core of
    # at least three particles across the cartridge (d/3 here) inside the quick far field
    raw = load_design(ROOT / "examples" / f"{name}.toml").to_dict()
    d_min = min(
        float(parse_quantity(h["charge"].get("diameter", h["diameter"]), "length", "diameter"))
        for h in raw["holes"]
    )
    raw["resolution"]["presets"]["explicit_core"] = {
        "spacing": 0.2,
        "loading": "explicit",
        "refinement": {"spacing": d_min / 3.0, "radius": 0.15, "growth": 1.5},
    }
    design = design_from_dict(raw, base_dir=ROOT / "examples")
    case = build_case(design, "explicit_core")
    st = case.state
    fire = design.firing_times()
    prim = design.primer_positions()
    for i, h in enumerate(design.holes):
        sel = (case.role == EXPLOSIVE) & (case.hole == i)
        seg = h.charge_segments()[0]
        rho = get_material(seg.material).density
        # equivalent_energy: the slot holds the row's real charge, ρ (πd²/4) L per spacing S
        real = rho * math.pi * seg.diameter**2 / 4.0 * seg.length / design.bench.spacing
        assert st.mass[sel].sum() == pytest.approx(real, rel=1e-9)
        D = get_material(seg.material).burn.D
        p = prim["hole"] == i
        expect = fire[p][0] + np.abs(_u(h, st.x[sel]) - prim["depth"][p][0]) / D
        assert np.allclose(st.t_light[sel], expect, atol=1e-12)
        # a decoupled 32 mm cartridge in a 42 mm hole: explosive only within 16 mm
        w = (st.x[sel] - np.asarray(h.collar)) @ np.array([-h.direction()[1], h.direction()[0]])
        assert np.all(np.abs(w) < 0.5 * seg.diameter)
    assert case.describe()["warnings"] == []


def test_air_layer_in_front_of_a_vertical_face():
    design = two_hole()
    bench = design.bench.model_copy(update={"face_angle": 90.0})
    case = build_case(design.model_copy(update={"bench": bench}), air_layer=1.0)
    st = case.state
    air = (case.role == AIR) & (case.hole < 0)
    x = st.x[air]
    assert np.all((x[:, 0] > 0.0) & (x[:, 0] < 1.0) & (x[:, 1] > 0.0) & (x[:, 1] < 6.0))
    assert st.mass[air].sum() == pytest.approx(RHO_AIR * 1.0 * 6.0, rel=1e-9)
    plain = build_case(design)
    assert not np.any(plain.role[plain.hole < 0] == AIR)  # default: free surface


def test_small_3d_case():
    refine = {"spacing": "25 mm", "radius": "0.1 m", "growth": 1.6}
    design = design_from_dict(block_3d(resolution={"spacing": "100 mm", "refinement": refine}))
    case = build_case(design)
    st = case.state
    vol = (2.0 * 2.6 + 0.5 * 0.6) * 1.2  # rock section (behind + below the floor) × width
    hole = math.pi * 0.05**2 * 2.2
    rock = case.role == ROCK
    # the bench lattice is exact here (vertical face); only the round hole is sampled
    assert st.mass[rock].sum() / 2714.0 == pytest.approx(vol - hole, abs=0.1 * hole)
    exp = case.role == EXPLOSIVE
    # 4 cells across the 100 mm hole sample the round section by centres: within 10 %
    assert st.mass[exp].sum() == pytest.approx(RHO_EMULSION * math.pi * 0.05**2 * 1.4, rel=0.1)
    r = np.hypot(st.x[exp, 0] + 1.0, st.x[exp, 2] - 0.6)
    assert np.all(r < 0.05)
    assert case.config.symmetry == [(2, 0.0), (2, 1.2)]
    assert case.config.gravity == (0.0, -9.81, 0.0)
    assert case.edges["back"].length.sum() == pytest.approx(1.2 * 2.6)
    assert np.allclose(st.dx0**3 * st.rho, st.mass)


def _moved(collar_x: float, inclination: str):
    raw = two_hole().to_dict()
    for h in raw["holes"]:
        h.pop("subdrill", None)
    raw["holes"][0]["inclination"] = "0 deg"
    raw["holes"][1]["collar"] = [collar_x, 6.0]
    raw["holes"][1]["inclination"] = inclination
    return design_from_dict(raw)


def test_overlapping_hole_lattices():
    # two vertical holes 0.35 m apart: their 0.3 m refinement cores overlap
    case = build_case(_moved(-3.35, "0 deg"))
    st = case.state
    s = st.h / case.options["h_factor"]
    pairs = cKDTree(st.x).query_pairs(0.2, output_type="ndarray")
    dist = np.linalg.norm(st.x[pairs[:, 0]] - st.x[pairs[:, 1]], axis=1)
    assert np.min(dist / np.minimum(s[pairs[:, 0]], s[pairs[:, 1]])) >= 0.5
    d = case.design
    area = abs(geo.polygon_area(d.rock_outline())) - sum(h.diameter * h.length for h in d.holes)
    assert st.mass[case.role == ROCK].sum() == pytest.approx(2714.0 * area, abs=2714 * 0.01)
    holes = case.describe()["holes"]
    assert holes[0]["explosive_mass_kg_per_m"] == pytest.approx(RHO_EMULSION * 0.1 * 4.0)
    assert holes[1]["explosive_mass_kg_per_m"] == pytest.approx(434.025)
    for i, h in enumerate(d.holes):  # no other particle inside either borehole
        u = _u(h, st.x)
        w = (st.x - np.asarray(h.collar)) @ np.array([-h.direction()[1], h.direction()[0]])
        inside = (u > 0) & (u < h.length) & (np.abs(w) < 0.05)
        assert np.all(case.hole[inside] == i)


def test_crossing_holes_are_refused():
    with pytest.raises(InputError) as err:
        build_case(_moved(-3.3, "5 deg"))
    assert err.value.field == "holes[1].collar" and "cuts into" in err.value.reason


def test_row_stemming_section_puts_rock_above_the_charge():
    """``bench.stemming_section = "row"``: the stemmed stretch of a 2D slot holds the rock
    the real row has there (same cells, the rock's material and density); 'slot' keeps
    the stemming. Nothing else changes: same particle count and positions."""
    slot = build_case(two_hole(), loading="borehole_pressure")
    over = two_hole().to_dict()
    over["bench"]["stemming_section"] = "row"
    row = build_case(design_from_dict(over), loading="borehole_pressure")
    assert np.count_nonzero(slot.role == STEMMING) > 0
    assert np.count_nonzero(row.role == STEMMING) == 0
    np.testing.assert_array_equal(row.state.x, slot.state.x)
    was = slot.role == STEMMING
    assert np.all(row.role[was] == ROCK)
    rho_rock = get_material("el_aljibe_rock").density
    np.testing.assert_allclose(row.state.rho[was], rho_rock, rtol=1e-12)
    np.testing.assert_array_equal(row.role[~was], slot.role[~was])


def test_row_stemming_section_refuses_collar_venting():
    over = two_hole().to_dict()
    over["bench"].update(stemming_section="row", venting="collar")
    with pytest.raises(InputErrors) as exc:
        design_from_dict(over)
    assert [e.field for e in exc.value.errors] == ["bench.stemming_section"]
