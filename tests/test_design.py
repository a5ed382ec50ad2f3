"""Blast-design input: geometry, derived quantities against hand computations, errors, CLI."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from rockblast.cli.main import cli
from rockblast.design import (
    Bench,
    Charge,
    ClusterMonitor,
    Deck,
    Design,
    Hole,
    Inclusion,
    InertDeck,
    JointSet,
    Layer,
    PointMonitor,
    Primer,
    Resolution,
    RockMass,
    RunControl,
    Stemming,
    Timing,
    blast_summary,
    burden_at_depths,
    design_from_dict,
    load_design,
    read_toml,
)
from rockblast.design.derived import point_burden
from rockblast.errors import InputError, InputErrors

ROOT = Path(__file__).resolve().parents[1]
EL_ALJIBE = ROOT / "examples" / "el_aljibe.toml"
MONG_SON = ROOT / "examples" / "mong_son.toml"
KALATONGKE = ROOT / "examples" / "kalatongke_section.toml"
RHO_EMULSION = 1177.5  # published-cases.md §1
RHO_ANFO = 931.0  # published-cases.md §5
RHO_KALATONGKE = 1320.0  # published-cases.md §2


def _simple(**hole_over) -> Design:
    """Vertical 10 m face, one vertical 100 mm hole 3 m behind it, 1 m subdrill."""
    hole = dict(
        name="A",
        collar=[-3.0, 10.0],
        diameter="100 mm",
        subdrill="1 m",
        charge=Charge(explosive="el_aljibe_emulsion", length="8 m"),
        stemming=Stemming(material="el_aljibe_stemming", length="3 m"),
    )
    hole.update(hole_over)
    return Design(
        name="simple",
        bench=Bench(
            height="10 m",
            face_angle=90,
            floor_in_front="2 m",
            rock_behind="10 m",
            rock_below="3 m",
            spacing="3.5 m",
        ),
        rock=RockMass(material="el_aljibe_rock"),
        holes=[Hole(**hole)],
        resolution=Resolution(spacing="50 mm"),
        run=RunControl(end_time="20 ms", output_interval="1 ms"),
    )


def _errors(fn) -> list[InputError]:
    with pytest.raises(InputErrors) as info:
        fn()
    assert info.value.errors
    return info.value.errors


# -- derived quantities against hand computations ----------------------------------------


def test_el_aljibe_charge_per_metre_and_mass():
    s = blast_summary(load_design(EL_ALJIBE))
    q = RHO_EMULSION * math.pi * 0.089**2 / 4.0
    assert q == pytest.approx(7.325, abs=5e-4)
    assert s["charge_per_metre_kg_m"][0] == pytest.approx(q, rel=1e-12)
    assert s["charge_mass_kg"][0] == pytest.approx(q * 10.4, rel=1e-12)
    # 2D plane strain: a slot of width d, rho d L per metre of thickness.
    assert s["section_charge_kg_per_m"][0] == pytest.approx(RHO_EMULSION * 0.089 * 10.4)
    assert s["stemming_length_m"][0] == 2.5
    # The example states an assumed spacing (S = 1.25 x mean burden), so it is used as given.
    assert s["spacing_assumed"] is False and s["spacing_m"] == 4.9
    # powder factor = charge / (mean burden x spacing x bench height)
    volume = s["burden_mean_m"][0] * 4.9 * 11.6
    assert s["powder_factor_kg_m3"][0] == pytest.approx(q * 10.4 / volume, rel=1e-9)


def _planar_el_aljibe():
    """El Aljibe with the planar 65 deg face and the collar at x = -7.80 m it had before
    the face was built through the measured burdens: a face whose burden has a closed form."""
    data = read_toml(EL_ALJIBE)
    data["bench"].pop("face_profile")
    data["bench"]["face_angle"] = "65 deg"
    data["holes"][0]["collar"] = ["-7.80 m", "11.6 m"]
    return design_from_dict(data)


def test_el_aljibe_hole_geometry():
    d = load_design(EL_ALJIBE)
    h = d.holes[0]
    i = math.radians(11.5)
    x_c = -7.402
    assert h.subdrill == pytest.approx(12.9 * math.cos(i) - 11.6, abs=1e-12)
    bottom = np.array([x_c + 12.9 * math.sin(i), 11.6 - 12.9 * math.cos(i)])
    np.testing.assert_allclose(h.bottom_point(), bottom, atol=1e-12)
    pp = d.primer_positions()
    np.testing.assert_allclose(pp["position"][0], bottom, atol=1e-12)
    assert pp["delay"][0] == 0.0
    seg = h.charge_segments()[0]
    np.testing.assert_allclose(seg.start, [x_c + 2.5 * math.sin(i), 11.6 - 2.5 * math.cos(i)])
    np.testing.assert_allclose(d.bench.crest, [-5.191, 11.6])


def test_el_aljibe_face_carries_the_measured_burdens():
    """published-cases.md §1: burden 2.47, 3.30, 3.40, 3.83, 4.10 m at heights 9.72 ... 3.02 m.

    The burden of a face point is its distance to the borehole axis (design.derived.
    point_burden), the one definition that builds the face and reports the clusters. The
    distance is recomputed here from the hole's collar and inclination: for a line through
    c with unit direction u, |(p - c) x u|. The face points are rounded to 1 mm.
    """
    heights = np.array([9.72, 7.56, 6.52, 4.97, 3.02])
    table = np.array([2.47, 3.30, 3.40, 3.83, 4.10])
    d = load_design(EL_ALJIBE)
    pts = d.monitor_points()
    i = math.radians(11.5)
    c, u = np.array([-7.402, 11.6]), np.array([math.sin(i), -math.cos(i)])
    for k, (y, b) in enumerate(zip(heights, table, strict=True)):
        p = pts[f"fragment_{k + 1}"]
        assert p[1] == y
        r = p - c
        assert abs(r[0] * u[1] - r[1] * u[0]) == pytest.approx(b, abs=2e-3)
        assert point_burden(d, p) == pytest.approx(b, abs=2e-3)


@pytest.mark.parametrize("preset", ["quick", "default"])
def test_el_aljibe_clusters_carry_the_measured_burdens(preset):
    """The built clusters' outermost particles lie within one particle spacing of the
    measured burden, and no cluster particle lies deeper than its radius plus a spacing."""
    from rockblast.assembly import build_case

    table = [2.47, 3.30, 3.40, 3.83, 4.10]
    d = load_design(EL_ALJIBE)
    case = build_case(d, preset, loading="borehole_pressure")
    s = d.at_resolution(preset).resolution.spacing
    for k, b in enumerate(table):
        ms = case.monitors[f"fragment_{k + 1}"]
        burdens = np.array([point_burden(d, p) for p in case.state.x[ms.ids]])
        assert abs(burdens.max() - b) <= s, (k, burdens)
        assert burdens.min() >= b - ms.radius - s, (k, burdens)


def test_el_aljibe_burden_column_along_the_hole():
    """The design's burden along the hole (shortest distance from the hole to the face)
    shrinks towards the crest as the table does, and is never larger than the face
    points' distance to the hole (the shortest distance between the hole and the face)."""
    heights = np.array([9.72, 7.56, 6.52, 4.97, 3.02])
    table = np.array([2.47, 3.30, 3.40, 3.83, 4.10])
    d = load_design(EL_ALJIBE)
    depths = (11.6 - heights) / math.cos(math.radians(11.5))
    b = burden_at_depths(d, 0, depths)
    np.testing.assert_allclose(b["elevation"], heights, atol=1e-12)
    assert np.all(b["burden"] <= table + 2e-3)
    assert np.all(np.diff(b["burden"]) > 0)  # grows with depth


def test_perpendicular_burden_matches_line_distance_formula():
    """Distance from (x_h(y), y) to the face line through the toe with outward normal
    n = (cos φ, sin φ), φ the face angle from vertical: B = −(x_h cos φ + y sin φ)."""
    d = _planar_el_aljibe()
    phi, beta = math.radians(25.0), math.radians(11.5)
    y = np.linspace(0.5, 9.5, 7)  # feet of the perpendiculars on the face
    x_h = -7.8 + (11.6 - y) * math.tan(beta)
    expected = -(x_h * math.cos(phi) + y * math.sin(phi))
    b = burden_at_depths(d, 0, (11.6 - y) / math.cos(beta))
    np.testing.assert_allclose(b["burden"], expected, rtol=1e-12)
    np.testing.assert_allclose(b["burden_horizontal"], -y * math.tan(phi) - x_h, rtol=1e-12)
    # Near the top the foot would lie above the crest: the nearest face point is the crest.
    y = 11.0
    x_h = -7.8 + (11.6 - y) * math.tan(beta)
    b = burden_at_depths(d, 0, [(11.6 - y) / math.cos(beta)])
    assert b["burden"][0] == pytest.approx(math.hypot(x_h + 11.6 * math.tan(phi), 11.6 - y))
    # the face-point burden on the planar face: the distance to the axis line
    p = np.array([-9.72 * math.tan(phi), 9.72])
    r = p - np.array([-7.8, 11.6])
    u = np.array([math.sin(beta), -math.cos(beta)])
    assert point_burden(d, p) == pytest.approx(abs(r[0] * u[1] - r[1] * u[0]), rel=1e-12)


def test_vertical_face_powder_factor_and_ratios():
    d = _simple()
    s = blast_summary(d)
    assert d.holes[0].length == pytest.approx(11.0)
    Q = RHO_EMULSION * math.pi * 0.1**2 / 4 * 8.0
    assert s["charge_mass_kg"][0] == pytest.approx(Q, rel=1e-12)
    assert s["burden_toe_m"][0] == pytest.approx(3.0)
    assert s["burden_charge_min_m"][0] == pytest.approx(3.0)
    assert s["rock_volume_m3"][0] == pytest.approx(3.0 * 3.5 * 10.0)
    assert s["powder_factor_kg_m3"][0] == pytest.approx(Q / 105.0, rel=1e-9)
    assert s["stemming_ratio"][0] == pytest.approx(1.0)
    assert s["subdrill_ratio"][0] == pytest.approx(1.0 / 3.0)
    assert s["burden_to_diameter"][0] == pytest.approx(30.0)
    assert s["spacing_assumed"] is False and s["warnings"] == []


def test_mong_son_parallel_hole():
    s = blast_summary(load_design(MONG_SON))
    assert s["burden_toe_m"][0] == pytest.approx(2.6, abs=1e-3)  # collar rounded to 1 mm
    assert s["burden_mean_m"][0] == pytest.approx(2.6, abs=1e-3)
    assert s["burden_charge_min_m"][0] == pytest.approx(2.6 * math.sin(math.radians(75)), abs=1e-3)
    Q = RHO_ANFO * math.pi * 0.076**2 / 4 * 5.8
    spacing = 3.25  # examples/mong_son.toml: bench.spacing (S/B = 1.25)
    assert s["powder_factor_kg_m3"][0] == pytest.approx(Q / (2.6 * spacing * 8.0), rel=1e-3)
    assert s["stemming_ratio"][0] == pytest.approx(
        3.2 / (2.6 * math.sin(math.radians(75))), rel=1e-3
    )


def test_kalatongke_section_reproduces_round_powder_factor():
    """37.5 kg per 47.61 m3 (published-cases.md §2); the section holds 5 + 5 x 4 cartridges."""
    s = blast_summary(load_design(KALATONGKE))
    assert s["total_charge_mass_kg"] == pytest.approx(7.5, rel=1e-3)
    assert s["powder_factor_total_kg_m3"] == pytest.approx(37.5 / 47.61, rel=1e-3)
    q = RHO_KALATONGKE * math.pi * 0.032**2 / 4
    assert s["charge_per_metre_kg_m"][0] == pytest.approx(q, rel=1e-12)
    assert s["burden_m"] == [
        None,
        pytest.approx(0.6),
        pytest.approx(0.6),
        pytest.approx(0.65),
        pytest.approx(0.65),
        pytest.approx(0.65),
    ]
    assert s["delay_s"] == pytest.approx([0.0, 0.025, 0.05, 0.075, 0.1, 0.125])


def test_second_row_burden_is_row_distance():
    d0 = _simple()
    back = d0.holes[0].model_copy(update={"name": "B", "collar": [-6.0, 10.0], "delay": 0.025})
    d = design_from_dict(
        {
            **d0.to_dict(),
            "holes": [d0.holes[0].model_dump(by_alias=True), back.model_dump(by_alias=True)],
        }
    )
    s = blast_summary(d)
    assert s["burden_toe_m"] == pytest.approx([3.0, 3.0])
    assert s["total_rock_volume_m3"] == pytest.approx(2 * 3.0 * 3.5 * 10.0)


# -- charge geometry, primers, timing, regions -------------------------------------------


def test_decks_segments_and_primers():
    d = _simple(
        subdrill=None,
        length="12 m",
        charge=Charge(
            explosive="el_aljibe_emulsion",
            decks=[Deck(top="3 m", bottom="5 m"), Deck(**{"from": "7 m", "length": "4 m"})],
        ),
        air_decks=[InertDeck(**{"from": "5 m", "to": "7 m"})],
        primers=[Primer(position="middle", deck=1), Primer(depth="4 m", delay="9 ms")],
    )
    h = d.holes[0]
    kinds = [(s.kind, s.top_depth, s.bottom_depth) for s in h.segments()]
    assert kinds == [("stemming", 0, 3), ("explosive", 3, 5), ("air", 5, 7), ("explosive", 7, 11)]
    assert h.segments()[2].material == "air"
    np.testing.assert_allclose(h.segments()[3].end, [-3.0, 10.0 - 11.0])
    pts = h.primer_points()
    assert [p.depth for p in pts] == [9.0, 4.0] and [p.deck for p in pts] == [1, 0]
    assert [p.delay for p in pts] == pytest.approx([0.0, 0.009])
    s = blast_summary(d)
    assert s["charge_length_m"][0] == pytest.approx(6.0)
    assert s["unfilled_length_m"][0] == pytest.approx(1.0)  # 11-12 m left empty
    assert any("neither charged nor stemmed" in w for w in s["warnings"])
    # Default primer: bottom of the deepest deck.
    d2 = _simple(primers=[])
    assert d2.holes[0].primer_points()[0].depth == pytest.approx(11.0)


def test_detonator_scatter():
    t = Timing(scatter="1 ms", scatter_fraction=0.02, seed=7)
    nominal = np.full(20000, 0.1)
    sigma = math.hypot(1e-3, 0.02 * 0.1)
    a, b = t.firing_times(nominal), t.firing_times(nominal)
    np.testing.assert_array_equal(a, b)  # reproducible from the seed
    assert abs(a.mean() - 0.1) < 4 * sigma / math.sqrt(nominal.size)
    assert a.std() == pytest.approx(sigma, rel=0.03)
    assert np.all(Timing(scatter="5 ms").firing_times(np.zeros(100)) >= 0.0)
    assert not np.array_equal(t.firing_times(nominal, seed=8), a)


def test_rock_regions_by_precedence():
    d0 = _simple()
    rock = RockMass(
        material="el_aljibe_rock",
        layers=[Layer(material="mong_son_limestone", bottom="2 m", top="4 m")],
        inclusions=[
            Inclusion(material="kalatongke_ore", polygon=[[-8, 6], [-6, 6], [-6, 8], [-8, 8]])
        ],
        joints=[
            JointSet(
                point=[-5.0, 3.0],
                dip="45 deg",
                dip_direction=0,
                aperture="0.1 m",
                material="soil_blast_soil",
            )
        ],
    )
    d = d0.model_copy(update={"rock": rock})
    pts = np.array([[-7, 1], [-7, 3], [-7, 7], [-5, 3], [-4.5, 2.5], [-4.5, 2.0], [1, 5]])
    got = list(d.rock_material_at(pts))
    assert got == [
        "el_aljibe_rock",
        "mong_son_limestone",
        "kalatongke_ore",
        "soil_blast_soil",
        "soil_blast_soil",
        "mong_son_limestone",
        "",
    ]


def test_design_in_code_equals_file_and_round_trips():
    f = load_design(EL_ALJIBE)
    assert design_from_dict(f.to_dict()) == f
    code = Design(
        name="el_aljibe",
        description=f.description,
        dimension=2,
        bench=Bench(
            height="11.6 m",
            face_profile=f.bench.face_profile,
            floor_in_front="3.2 m",
            rock_behind="23 m",
            rock_below="11 m",
            spacing="4.9 m",
            charge_scaling="equivalent_energy",
            stemming_section="row",
        ),
        rock=RockMass(material="el_aljibe_rock"),
        holes=[
            Hole(
                name="H1",
                collar=["-7.402 m", "11.6 m"],
                inclination=11.5,
                azimuth=0,
                diameter="89 mm",
                length="12.9 m",
                charge=Charge(explosive="el_aljibe_emulsion", length="10.4 m"),
                stemming=Stemming(material="el_aljibe_stemming", length="2.5 m"),
                primers=[Primer(position="bottom")],
            )
        ],
        timing=Timing(seed=1),
        resolution=f.resolution,
        boundaries=f.boundaries,
        run=RunControl(
            end_time="60 ms",
            output_interval="1 ms",
            checkpoint_interval="10 ms",
            monitor_interval="0.05 ms",
        ),
        monitors=[
            ClusterMonitor(kind="cluster", name=f"fragment_{k + 1}", face_height=y, radius=0.2)
            for k, y in enumerate([9.72, 7.56, 6.52, 4.97, 3.02])
        ]
        + [
            PointMonitor(name=f"gauge_{n}", position=p)
            for n, p in (
                ("back_2m", [-8.5, 6.0]),
                ("back_4m", [-10.5, 6.0]),
                ("back_5m", [-12.0, 6.0]),
                ("below_2m", [-5.0, -3.0]),
            )
        ],
    )
    assert code == f


def test_resolution_presets():
    d = load_design(EL_ALJIBE, preset="graded")
    assert d.resolution.spacing == pytest.approx(0.1)
    assert d.resolution.refinement.spacing == pytest.approx(0.03)
    # Rock area: the domain box less the air in front of the face (rectangle + the area
    # between the face polyline and the vertical through the toe, by the trapezoid rule).
    face = np.asarray(d.bench.face, float)
    setback = -face[-1, 0]
    recess = -np.sum(np.diff(face[:, 1]) * 0.5 * (face[1:, 0] + face[:-1, 0]))
    area = (23 + setback + 3.2) * 22.6 - (3.2 * 11.6 + recess)
    zone = 2 * 0.3 * 10.4  # strip 2r wide along the charge
    expected = (area - zone) / 0.1**2 + zone / 0.03**2
    assert blast_summary(d)["particle_count_estimate"] == pytest.approx(expected, abs=1)
    fine = blast_summary(load_design(EL_ALJIBE, preset="paper"))["particle_count_estimate"]
    assert fine == pytest.approx(area / 0.015**2, abs=1)
    errs = _errors(lambda: load_design(EL_ALJIBE, preset="nope"))
    assert errs[0].field == "resolution.preset" and "quick" in errs[0].reason


def test_user_library_relative_to_design(tmp_path):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "mine.toml").write_text(
        '[my_stemming]\nkind = "stemming"\ndensity = "1800 kg/m3"\nsource = "test entry"\n'
    )
    text = EL_ALJIBE.read_text().replace(
        'material = "el_aljibe_stemming"', 'material = "my_stemming"'
    )
    text += '\n[materials]\nlibrary = ["lib/mine.toml"]\n'
    (tmp_path / "d.toml").write_text(text)
    d = load_design(tmp_path / "d.toml")
    assert d.materials.library == [str((tmp_path / "lib" / "mine.toml").resolve())]
    assert d.holes[0].stemming.material == "my_stemming"
    errs = _errors(lambda: design_from_dict(read_toml(tmp_path / "d.toml"), base_dir=ROOT))
    assert errs[0].field == "materials.library[0]"


# -- bad input: every error names the field, the value and the reason --------------------


def _corrupt(edit):
    data = read_toml(EL_ALJIBE)
    edit(data)
    return lambda: design_from_dict(data)


H = lambda d: d["holes"][0]  # noqa: E731
CASES = [
    ("unknown key", lambda d: H(d).update(diamter="89 mm"), "holes[0].diamter", "diameter"),
    ("missing", lambda d: H(d).pop("diameter"), "holes[0].diameter", "missing"),
    ("wrong unit", lambda d: H(d).update(diameter="89 ms"), "holes[0].diameter", "time"),
    ("negative", lambda d: H(d).update(diameter="-89 mm"), "holes[0].diameter", "positive"),
    (
        "collar in air",
        lambda d: H(d).update(collar=[-7.8, 13.0]),
        "holes[0].collar",
        "outside the rock",
    ),
    ("too long", lambda d: H(d).update(length="40 m"), "holes[0].length", "leaves the rock"),
    (
        "crosses face",
        lambda d: H(d).update(inclination=40.0, length="16 m"),
        "holes[0].inclination",
        "open air",
    ),
    (
        "charge too long",
        lambda d: H(d)["charge"].update(length="11 m"),
        "holes[0].charge.length",
        "longer than the hole",
    ),
    (
        "decks overlap",
        lambda d: H(d).update(
            charge={
                "explosive": "el_aljibe_emulsion",
                "decks": [{"from": "3 m", "to": "8 m"}, {"from": "7 m", "length": "2 m"}],
            }
        ),
        "holes[0].charge.decks[1]",
        "overlaps",
    ),
    (
        "primer outside",
        lambda d: H(d).update(primers=[{"depth": "1 m"}]),
        "holes[0].primers[0].depth",
        "not inside an explosive",
    ),
    (
        "unknown material",
        lambda d: H(d)["charge"].update(explosive="el_aljibe_emulsio"),
        "holes[0].charge.explosive",
        "el_aljibe_emulsion",
    ),
    (
        "not explosive",
        lambda d: H(d)["charge"].update(explosive="el_aljibe_rock"),
        "holes[0].charge.explosive",
        "rock material",
    ),
    (
        "rock slot",
        lambda d: d["rock"].update(material="anfo"),
        "rock.material",
        "explosive material",
    ),
    ("azimuth in 2D", lambda d: H(d).update(azimuth=90), "holes[0].azimuth", "x-y plane"),
    (
        "3D collar in 2D",
        lambda d: H(d).update(collar=[-7.8, 11.6, 0.0]),
        "holes[0].collar",
        "2 coordinates",
    ),
    ("monitor kind", lambda d: d["monitors"][0].update(kind="blob"), "monitors[0].kind", "one of"),
    (
        "monitor off face",
        lambda d: d["monitors"][0].update(face_height="20 m"),
        "monitors[0].face_height",
        "on the face",
    ),
    (
        "bad boundary",
        lambda d: d["boundaries"].update(back="absorbing"),
        "boundaries.back.kind",
        "non_reflecting",
    ),
    (
        "ground friction",
        lambda d: d["boundaries"].update(bottom={"kind": "ground"}),
        "boundaries.bottom.friction",
        "friction",
    ),
    (
        "output interval",
        lambda d: d["run"].update(output_interval="1 s"),
        "run.output_interval",
        "end_time",
    ),
    ("subdrill disagrees", lambda d: H(d).update(subdrill="3 m"), "holes[0].subdrill", "1.041"),
    ("type", lambda d: d["bench"].update(height=[11.6]), "bench.height", "number"),
    ("dimension", lambda d: d.update(dimension=4), "dimension", "2 or 3"),
]


@pytest.mark.parametrize("name,edit,field,text", CASES, ids=[c[0] for c in CASES])
def test_bad_input_names_the_field(name, edit, field, text):
    errs = _errors(_corrupt(edit))
    hit = [e for e in errs if e.field == field]
    assert hit, [str(e) for e in errs]
    assert text in hit[0].reason or text in str(hit[0])
    assert field in str(hit[0])


def test_errors_in_code_are_input_errors_too():
    errs = _errors(
        lambda: Hole(collar=[0, 0], diameter="-1 mm", charge=Charge(explosive="x", length=1))
    )
    assert errs[0].field == "diameter"
    errs = _errors(lambda: _simple(charge=Charge(explosive="el_aljibe_emulsion", length="9 m")))
    assert errs[0].field == "holes[0].charge.length"


def test_toml_syntax_error_names_file_and_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[bench]\nheight = = 3\n')
    errs = _errors(lambda: load_design(bad))
    assert errs[0].field == f"{bad}:3:10" and "invalid TOML" in errs[0].reason
    errs = _errors(lambda: load_design(tmp_path / "missing.toml"))
    assert "cannot read" in errs[0].reason


# -- the CLI ---------------------------------------------------------------------------------


def test_check_json_is_one_object_with_units():
    res = CliRunner().invoke(cli, ["check", str(EL_ALJIBE), "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    for key in (
        "burden_toe_m",
        "powder_factor_kg_m3",
        "charge_per_metre_kg_m",
        "stemming_ratio",
        "powder_factor_total_kg_m3",
        "particle_count_estimate",
    ):
        assert key in out
    assert out["charge_per_metre_kg_m"][0] == pytest.approx(7.3254, abs=1e-4)
    assert len(out["burden_profile"][0]["burden_m"]) == 41


def test_check_human_table():
    res = CliRunner().invoke(cli, ["check", str(KALATONGKE)])
    assert res.exit_code == 0, res.output
    # regression check: 0.787 is the code's own output for Kalatongke (the formula is
    # verified by the derived-quantity tests); it guards the printed table against change
    assert "powder factor 0.787 kg/m3" in res.stdout
    assert "row_6" in res.stdout


@pytest.mark.parametrize(
    "text,field",
    [
        ("[bench\nheight = 1\n", "bad.toml:1"),
        ("", "bench"),
    ],
)
def test_check_bad_files_exit_2_write_nothing(tmp_path, monkeypatch, text, field):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "bad.toml").write_text(text)
    before = sorted(p.name for p in tmp_path.iterdir())
    res = CliRunner().invoke(cli, ["check", "bad.toml"])
    assert res.exit_code == 2
    assert field in res.stderr and "Traceback" not in res.stderr + res.stdout
    assert res.stdout == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_documented_example_and_api_run(monkeypatch):
    import tomllib

    text = (ROOT / "docs" / "design-format.md").read_text()
    example = text.split("```toml", 1)[1].split("```", 1)[0]
    d = design_from_dict(tomllib.loads(example))
    s = blast_summary(d)
    assert s["hole_names"] == ["front", "back"]
    assert d.holes[0].length == pytest.approx(13.0 / math.cos(math.radians(10.0)))
    assert s["burden_toe_m"] == pytest.approx([5.12 - 12 * math.tan(math.radians(10)), 3.0])
    assert d.boundaries.front.kind == "ground" and d.boundaries.front.friction == 0.6
    monkeypatch.chdir(ROOT)
    exec(text.split("```python", 1)[1].split("```", 1)[0], {})
