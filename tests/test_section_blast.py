"""The bonded-particle section design (design/section.py) end to end: the Cui et al. (2023)
double-hole example at its quick preset run by `rockblast run --quick` (the CLI function
the other examples use), its energy books, the second hole's delay, the layers of the built
specimen, the outputs' helpers against hand-made cases, and the bad input.

References and tolerances: the energy balance closes within 2 % of the work the expansion
put in (the issue's 2 %; docs/dem.md measured 1 % on the 20 MPa loaded block, the quick
run here 0.07 %), recomputed from the columns of energy.csv, not from the system's total;
the second hole loads the rock first within one step after its delay (0.8 ms at the quick
preset's scale 0.2); the layers' discs and bonds carry their own micro-parameters at the
stated thickness within one particle diameter."""

from __future__ import annotations

import copy
import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from conftest import key_paths
from rockblast.analysis.bonded import (
    break_history,
    crack_segments,
    force_rose,
    fragments,
    gradation,
)
from rockblast.assembly.section import build_section_case
from rockblast.cli.main import cli
from rockblast.design import design_from_dict, load_design
from rockblast.errors import InputErrors
from rockblast.io.csv import read_history_csv

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "cui_double_hole.toml"
RAW = tomllib.loads(EXAMPLE.read_text())
DOC = (ROOT / "docs" / "output.md").read_text()


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    """`rockblast run cui_double_hole.toml --quick` (≈ 30 s on one core, under load)."""
    out = tmp_path_factory.mktemp("cui") / "run"
    res = CliRunner().invoke(cli, ["run", str(EXAMPLE), "--quick", "--output", str(out), "--json"])
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout), out


def test_the_quick_run_closes_its_energy_balance_within_2_percent(quick):
    summary, out = quick
    cols, rows = read_history_csv(out / "energy.csv")
    c = {k: rows[:, cols.index(k)] for k in cols}
    assert rows.shape[0] == summary["steps"] + 1  # a row per step, and t = 0
    stores = c["kinetic_J"] + c["bond_strain_J"] + c["contact_strain_J"]
    gone = c["friction_J"] + c["damping_J"] + c["bond_break_J"] + c["boundary_J"]
    error = (stores - stores[0]) + (gone - gone[0]) - c["expansion_J"]
    put_in = c["expansion_J"].max()
    assert put_in > 1e5  # J/m: the holes did work, the books have something to close
    assert np.abs(error).max() < 0.02 * put_in
    np.testing.assert_allclose(error, c["error_J"], atol=1e-6 * put_in)
    assert summary["energy"]["max_relative_error"] < 0.02
    # the books' stores moved: the blast reached kinetic, friction and the boundary
    assert c["friction_J"][-1] > 0.01 * put_in and c["boundary_J"][-1] > 0.01 * put_in


def test_the_second_hole_loads_no_earlier_than_its_delay(quick):
    summary, _ = quick
    holes = summary["section"]["holes"]
    first = summary["holes_first_loading_s"]
    dt = summary["dt_s"]
    assert holes[1]["delay_s"] == pytest.approx(4e-3 * 0.2)  # the design's 4 ms at scale 0.2
    for hole, t in zip(holes, first, strict=True):
        assert hole["delay_s"] <= t <= hole["delay_s"] + 2.0 * dt
    # bonds broke in tension and in shear, in both layers, and the history counts them
    b = summary["bonds"]
    assert b["broken_tension"] > 0 and b["broken_shear"] > 0 and min(b["broken_by_layer"]) > 0
    assert b["history"]["tension"][-1] == b["broken_tension"]
    assert b["initial"] == b["intact"] + b["broken_tension"] + b["broken_shear"]


def test_the_quick_run_writes_the_report_and_its_figures(quick):
    summary, out = quick
    figures = ("energy", "breaks", "cracks", "fragments", "roses", "velocity")
    for name in ("report.md", *(f"{f}.png" for f in figures)):
        assert (out / name).is_file(), name
    _, cracks = read_history_csv(out / "cracks.csv")
    assert cracks.shape[0] == summary["bonds"]["broken_tension"] + summary["bonds"]["broken_shear"]
    _, frag = read_history_csv(out / "fragments.csv")
    f = summary["fragments"]
    assert frag[0, 0] == pytest.approx(f["largest_area_m2"])
    assert frag[:, 0].sum() == pytest.approx(f["total_area_m2"])
    # the discs' solid area: (1 − porosity) of the section, to the packing's porosity change
    w, h = summary["section"]["width_m"], summary["section"]["height_m"]
    holes = sum(math.pi * x["radius_m"] ** 2 for x in summary["section"]["holes"])
    assert 0.78 < f["total_area_m2"] / (w * h - holes) < 0.86


def _section_doc() -> str:
    start = DOC.index("## Bonded-particle sections")
    nxt = DOC.find("\n## ", start + 3)
    return DOC[start : nxt if nxt >= 0 else len(DOC)]


def _paths(obj):
    """Summary key paths; the layers' roses (keyed layer0, layer1, …) as
    ``contact_rose.layerK``."""

    def rename(prefix, k):
        return "layerK" if prefix == "contact_rose." and k.startswith("layer") else k

    return key_paths(obj, rename=rename)


def test_every_summary_key_file_and_energy_column_is_documented(quick):
    summary, out = quick
    import re

    ticked = set(re.findall(r"`([^`\n]+)`", _section_doc()))
    keys = set(_paths({k: v for k, v in summary.items() if k != "output_dir"}))
    assert not sorted(keys - ticked), f"undocumented: {sorted(keys - ticked)}"
    cols, _ = read_history_csv(out / "energy.csv")
    assert not set(cols) - ticked
    assert not {p.name for p in out.iterdir()} - ticked


SMALL = {
    "name": "two_layers",
    "section": {
        "width": "1.2 m",
        "height": "1.0 m",
        "in_situ_stress": "1 MPa",
        "layers": [
            {
                "material": "limestone_bonded",
                "thickness": "0.4 m",
                "modulus": "3.1 GPa",
                "poisson": 0.3,
                "bonded": {"tensile_strength": "12 MPa"},
            },
            {"material": "sandstone_bonded", "modulus": "65.3 GPa", "poisson": 0.14},
        ],  # fmt: skip
        "holes": [
            {
                "center": ["0.6 m", "0.3 m"],
                "radius": "143 mm",
                "pressure": {"peak": "200 MPa", "period": "0.2 ms"},
            }
        ],  # fmt: skip
    },
    "resolution": {"r_min": "30 mm", "r_max": "45 mm"},
    "run": {"end_time": "0.1 ms", "output_interval": "0.05 ms"},
}


@pytest.fixture(scope="module")
def small():
    """A 1.2 m × 1.0 m two-layer section, one hole, discs 30–45 mm (≈ 6 s)."""
    return build_section_case(design_from_dict(SMALL))


def test_the_layers_carry_their_micro_parameters_at_the_stated_thickness(small):
    case = small
    s = case.system
    st, b = s.state, s.bonds
    y_int = 1.0 - 0.4
    soft, hard = st.group == 0, st.group == 1
    assert soft.sum() > 30 and hard.sum() > 30
    # the interface lies at the stated thickness within one particle diameter
    seen = 0.5 * (st.x[hard, 1].max() + st.x[soft, 1].min())
    assert abs(seen - y_int) < 2 * 0.045
    assert np.all(st.x[soft, 1] >= y_int) and np.all(st.x[hard, 1] < y_int)
    # densities, contact stiffness (k_n = E* t) and friction of each layer
    rho = st.mass / (math.pi * st.r**2)
    np.testing.assert_allclose(rho[soft], 2700.0)
    np.testing.assert_allclose(rho[hard], 2600.0)
    assert s._par[0, 0, 0] == pytest.approx(2.5e9) and s._par[1, 1, 0] == pytest.approx(51e9)
    assert s._par[0, 0, 4] == 0.2 and s._par[1, 1, 4] == 1.0 and s._par[0, 1, 4] == 0.2
    # bonds: k̄n = Ē/(r_a + r_b), σ̄c (the override for the soft layer), c̄, tan φ̄
    gi, gj = st.group[b.pair[:, 0]], st.group[b.pair[:, 1]]
    rsum = st.r[b.pair[:, 0]] + st.r[b.pair[:, 1]]
    for g, (e, sc, coh, phi) in enumerate([(2.5e9, 12e6, 5e6, 10.0), (42e9, 30e6, 350e6, 65.0)]):
        own = (gi == g) & (gj == g)
        assert own.sum() > 20
        np.testing.assert_allclose(b.geo[own, 0], e / rsum[own], rtol=1e-12)
        want = np.tile([sc, coh, math.tan(math.radians(phi))], (int(own.sum()), 1))
        np.testing.assert_allclose(b.strength[own], want)
    across = gi != gj
    assert across.any()  # bonds across the interface take the weaker (soft) layer's
    np.testing.assert_allclose(b.strength[across, 0], 12e6)


def test_the_case_steps_as_a_system_of_the_simulation_bit_for_bit(small):
    """The section's DEM is a System of rockblast.simulation: Simulation([dem]).step is the
    system's own step, to the bit, through the hole's loading."""
    import copy as cp

    lone = cp.deepcopy(small.system)
    sim = small.simulation()
    (dem,) = sim.systems
    dem_copy = cp.deepcopy(dem)  # the simulation's system, untouched by the lone run
    sim = type(sim)([dem_copy])
    dt = lone.stable_dt()
    for _ in range(40):
        lone.step(dt)
        sim.step(dt)
    assert sim.time == lone.time and sim.step_count == lone.step_count
    np.testing.assert_array_equal(dem_copy.state.x, lone.state.x)
    np.testing.assert_array_equal(dem_copy.load_work, lone.load_work)
    assert lone.load_work[-1] > 0.0  # the hole did work in these 40 steps


# validation tier: the default suite reached 19 min 28 s from a fresh clone
@pytest.mark.validation
def test_a_resumed_section_run_equals_the_uninterrupted_one(tmp_path):
    """The DEM's state through the run loop's checkpoint (contacts and bonds of varying
    length, the breaks, the loads' state): stopped at 0.1 ms and resumed to 0.2 ms (a
    200 MPa pulse that breaks bonds), the books and breaks are those of one run to 0.2 ms,
    to the bit."""
    from rockblast.blast import run_blast

    d = design_from_dict(SMALL)
    run_blast(d, output=tmp_path / "a", end_time=0.1e-3, report=False)
    a = run_blast(d, output=tmp_path / "a", end_time=0.2e-3, resume=True, report=False)
    b = run_blast(d, output=tmp_path / "b", end_time=0.2e-3, report=False)
    assert a["steps"] == b["steps"] > 50
    assert a["bonds"]["broken_tension"] + a["bonds"]["broken_shear"] > 0  # bonds left the list
    assert a["energy"] == b["energy"] and a["bonds"] == b["bonds"]
    _, ra = read_history_csv(tmp_path / "a" / "energy.csv")
    _, rb = read_history_csv(tmp_path / "b" / "energy.csv")
    np.testing.assert_array_equal(ra, rb)


def test_fragments_gradation_cracks_and_break_history_on_hand_made_cases():
    r = np.array([1.0, 1.0, 2.0, 1.0, 1.0])
    labels, area = fragments(5, np.array([[0, 1], [1, 2], [3, 4]]), r)
    assert labels[0] == labels[1] == labels[2] != labels[3] == labels[4]
    assert sorted(area) == pytest.approx(sorted([math.pi * 6.0, math.pi * 2.0]))
    g = gradation([1.0, 1.0, 2.0], bins=3)  # 25 % of the area in each 1 m², 50 % in 2 m²
    assert g["passing"] == pytest.approx([0.5, 0.5, 1.0]) and g["a50_m2"] == 1.0
    seg = crack_segments(np.array([[0.0, 0.0], [3.0, 0.0]]), np.array([2.0, 1.0]), [0], [1])
    # at the contact point, 2 min(r) wide across the line of centres
    np.testing.assert_allclose(sorted(seg[0].tolist()), [[2.0, -1.0], [2.0, 1.0]])
    # contacts along 0°, 90° and 180° (the same direction as 0°) with forces 1, 2, 4 N, in
    # sectors of 45°: 0° and 180° in [0°, 45°), 90° in [90°, 135°)
    xs = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]])
    rose = force_rose([1, 2, 3], [0, 0, 0], np.array([[1.0, 0], [0, 2.0], [-4.0, 0]]), xs, 4)
    assert rose["angle_deg"] == [22.5, 67.5, 112.5, 157.5]
    assert rose["force_N"] == [5.0, 0.0, 2.0, 0.0] and rose["contacts"] == [2, 0, 1, 0]
    h = break_history([1.0, 2.0, 2.5], ["tension", "shear", "tension"], [0.0, 2.0, 3.0])
    assert h["tension"] == [0, 1, 2] and h["shear"] == [0, 1, 1]


def _bad(edit):
    raw = copy.deepcopy(RAW)
    edit(raw)
    with pytest.raises(InputErrors) as exc:
        design_from_dict(raw, base_dir=EXAMPLE.parent)
    return {e.field: e.reason for e in exc.value.errors}


@pytest.mark.parametrize(
    ("edit", "field", "said"),
    [
        (lambda d: d["section"]["holes"][1].update(center=["14.95 m", "5 m"]),
         "section.holes[1].center", "inside the section"),
        (lambda d: d["section"]["holes"][1].update(center=["6.2 m", "5 m"]),
         "section.holes[1].center", "overlaps hole H1"),
        (lambda d: d["section"]["layers"][0].update(thickness="12 m"),
         "section.layers[0].thickness", "more than the section's height"),
        (lambda d: d["section"]["holes"][1].update(delay="-2 ms"),
         "section.holes[1].delay", "negative"),
        (lambda d: d["section"]["layers"][0].update(bonded={"tensile_strength": "-1 MPa"}),
         "section.layers[0].bonded.tensile_strength", "positive"),
        (lambda d: d["section"]["layers"][1].update(bonded={"friction_angle": "90 deg"}),
         "section.layers[1].bonded.friction_angle", "[0°, 90°)"),
        (lambda d: d["section"]["layers"][1].update(bonded={"radius_multiplier": 1.5}),
         "section.layers[1].bonded.radius_multiplier", "between"),
        (lambda d: d["section"]["layers"][0].update(material="mong_son_limestone"),
         "section.layers[0].material", "bonded-particle"),
        (lambda d: d["resolution"].update(r_min="0.2 m", r_max="0.3 m"),
         "resolution.r_min", "no disc"),
    ],
)  # fmt: skip
def test_bad_section_input_names_the_field(edit, field, said):
    errors = _bad(edit)
    assert field in errors and said in errors[field], errors


def test_a_preset_whose_scale_squeezes_the_holes_together_is_refused():
    d = load_design(EXAMPLE)
    raw = copy.deepcopy(RAW)
    raw["resolution"]["presets"]["quick"]["scale"] = 0.05  # holes 0.15 m apart, a = 0.143
    d = design_from_dict(raw, base_dir=EXAMPLE.parent)
    with pytest.raises(InputErrors) as exc:
        d.at_resolution("quick")
    assert exc.value.errors[0].field == "resolution.presets.quick.scale"


def test_check_prints_the_section_at_its_preset():
    res = CliRunner().invoke(cli, ["check", str(EXAMPLE), "--preset", "quick", "--json"])
    assert res.exit_code == 0, res.output
    r = json.loads(res.stdout)
    assert (r["width_m"], r["height_m"]) == pytest.approx((3.0, 2.0))  # 15 m × 10 m at 0.2
    assert [lay["bottom_m"] for lay in r["layers"]] == pytest.approx([1.2, 0.0])  # H_S 0.8 m
    assert [h["delay_s"] for h in r["holes"]] == pytest.approx([0.0, 0.8e-3])
    # (1 − n) W H / (π r̄²), r̄² = (r0² + r0 r1 + r1²)/3 for r in [40, 60] mm
    assert r["disc_count_estimate"] == int(0.84 * 6.0 / (math.pi * (0.0016 + 0.0024 + 0.0036) / 3))


def test_cli_exits_2_for_bad_section_input_and_for_a_bonded_rock_in_an_sph_bench(tmp_path):
    raw = EXAMPLE.read_text().replace('delay = "4 ms"', 'delay = "-4 ms"')
    (tmp_path / "bad.toml").write_text(raw)
    res = CliRunner().invoke(cli, ["run", str(tmp_path / "bad.toml"), "--quick", "--json"])
    assert res.exit_code == 2
    (e,) = json.loads(res.stdout)["errors"]
    assert e["field"] == "section.holes[1].delay"
    bench = (ROOT / "examples" / "minimal.toml").read_text()
    bench = bench.replace('material = "mong_son_limestone"', 'material = "sandstone_bonded"')
    (tmp_path / "bench.toml").write_text(bench)
    res = CliRunner().invoke(cli, ["check", str(tmp_path / "bench.toml"), "--json"])
    assert res.exit_code == 2
    (e,) = json.loads(res.stdout)["errors"]
    assert e["field"] == "rock.material" and "bonded-particle (DEM)" in e["reason"]


def test_a_sweep_row_of_a_section_run_carries_its_books_and_fragments(quick):
    """sweep.json's section columns are the quick run's own figures (docs/studies.md)."""
    from rockblast.study.sweep import SECTION_COLUMNS, sweep_row

    summary, out = quick
    row = sweep_row(
        {"summary": summary, "label": "x", "values_si": [0.0], "status": "ok", "output": "o"},
        "0ms",
    )
    assert set(SECTION_COLUMNS) <= set(row)
    assert row["bonds_broken_tension"] == summary["bonds"]["broken_tension"]
    assert row["largest_fragment_share"] == summary["fragments"]["largest_share"]
    assert row["expansion_work_J"] == summary["energy"]["expansion_J"]
    assert row["energy_relative_error"] == summary["energy"]["relative_error"] < 0.02


def _charged(charge):
    raw = copy.deepcopy(SMALL)
    raw["section"]["holes"][0]["pressure"] = {"charge": charge, "period": "0.2 ms"}
    return design_from_dict(raw)


def test_a_holes_peak_pressure_from_its_charge_is_cui_s_formula():
    """Cui et al.'s explosive (1000 kg/m³, 3000 m/s) in the 143 mm hole of the sandstone
    layer (E 65.3 GPa, ν 0.14, discs 2600 kg/m³ at n = 0.16), by hand: coupled
    ρ_r = 2184 kg/m³, c_p = √(E/((1 − ν²)ρ_r)) = 5522 m/s, P = 2.25 GPa · 2/(1 + 0.2487)
    = 3.604 GPa (the paper used 4 GPa); decoupled, a 100 mm cartridge,
    P = (1/8)·1000·3000²·(0.1/0.143)⁶·10 = 1.316 GPa."""
    from rockblast.assembly.section import charge_peak, layer_params
    from rockblast.dem.blast_model import Layer

    def peak(charge):
        d = _charged(charge)
        layers = [
            Layer(b, t, p, rho, float(lay.modulus), float(lay.poisson))
            for (b, t), (p, rho), lay in zip(
                d.layer_bands(), layer_params(d), d.section.layers, strict=True
            )
        ]
        assert d.hole_layer(0) == 1  # the hole sits in the sandstone, below 0.6 m
        return d.peak(0, charge_peak(d, 0, layers))

    coupled = peak({"density": "1000 kg/m3", "vod": "3000 m/s"})
    assert coupled == pytest.approx(3.604e9, rel=1e-3)
    decoupled = peak({"density": "1000 kg/m3", "vod": "3000 m/s", "charge_radius": "100 mm"})
    assert decoupled == pytest.approx(1.316e9, rel=1e-3)


@pytest.mark.parametrize(
    ("pressure", "field"),
    [
        ({"period": "0.2 ms"}, "section.holes[0].pressure.peak"),
        (
            {"peak": "1 GPa", "charge": {"density": "1000 kg/m3", "vod": "3 km/s"},
             "period": "1 ms"},
            "section.holes[0].pressure.peak",
        ),
        (
            {"charge": {"density": "1000 kg/m3", "vod": "3 km/s", "charge_radius": "0.2 m"},
             "period": "1 ms"},
            "section.holes[0].pressure.charge.charge_radius",
        ),
        (
            {"charge": {"density": "1000 kg/m3", "vod": "3 km/s", "n": 20}, "period": "1 ms"},
            "section.holes[0].pressure.charge.n",
        ),
    ],
)  # fmt: skip
def test_a_hole_needs_one_peak_and_a_charge_that_fits(pressure, field):
    raw = copy.deepcopy(SMALL)
    raw["section"]["holes"][0]["pressure"] = pressure
    with pytest.raises(InputErrors) as exc:
        design_from_dict(raw)
    assert field in {e.field for e in exc.value.errors}, exc.value.errors


def test_check_prints_a_charged_hole_without_its_peak(tmp_path):
    """`rockblast check` of a section whose hole gives its charge: the peak is known only
    once the case is built, so it is null in the JSON and said so in the text (exit 0)."""
    import tomli_w

    raw = copy.deepcopy(SMALL)
    raw["section"]["holes"][0]["pressure"] = {
        "charge": {"density": "1000 kg/m3", "vod": "3000 m/s"},
        "period": "0.2 ms",
    }
    path = tmp_path / "charged.toml"
    path.write_text(tomli_w.dumps(raw))
    res = CliRunner().invoke(cli, ["check", str(path)])
    assert res.exit_code == 0, res.output
    assert "peak from its charge" in res.output
    res = CliRunner().invoke(cli, ["check", str(path), "--json"])
    assert res.exit_code == 0 and json.loads(res.output)["holes"][0]["peak_Pa"] is None
