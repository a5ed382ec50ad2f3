"""Sweeps: parameter paths, the delay semantics of rows, material variants, Dask tasks and
the ``rockblast sweep`` command — with a fast fake of run_blast (never the solver)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from conftest import write_summary
from rockblast.design import design_from_dict, read_toml
from rockblast.errors import InputError, InputErrors
from rockblast.study import firing_groups, make_spec, run_variant, set_path, sweep

ROOT = Path(__file__).resolve().parents[1]
EL_ALJIBE = ROOT / "examples" / "el_aljibe.toml"


def hole(name, x, delay, primer_delay=None):
    primer = (
        f'\n[[holes.primers]]\nposition = "bottom"\ndelay = "{primer_delay}"\n'
        if primer_delay
        else ""
    )
    return f"""
[[holes]]
name = "{name}"
collar = ["{x} m", "12 m"]
inclination = "10 deg"
diameter = "102 mm"
length = "13.2 m"
delay = "{delay}"
[holes.charge]
explosive = "anfo"
length = "9.5 m"
[holes.stemming]
material = "el_aljibe_stemming"
length = "3.0 m"
{primer}"""


def three_rows(tmp_path, delays=("42 ms", "0 ms", "17 ms"), primer_delay=None) -> Path:
    """Back, front and middle rows (listed out of order) of a 12 m bench."""
    text = """
name = "three_rows"
[bench]
height = "12 m"
face_angle = "80 deg"
floor_in_front = "10 m"
rock_behind = "15 m"
rock_below = "6 m"
charge_scaling = "slot"
[rock]
material = "el_aljibe_rock"
[resolution]
spacing = "100 mm"
[resolution.presets.quick]
spacing = "200 mm"
[run]
end_time = "50 ms"
output_interval = "5 ms"
[[monitors]]
kind = "cluster"
name = "low"
face_height = "3 m"
[[monitors]]
kind = "cluster"
name = "high"
face_height = "9 m"
"""
    text += (
        hole("back", -11.12, delays[0])
        + hole("front", -5.12, delays[1], primer_delay)
        + hole("middle", -8.12, delays[2])
    )
    p = tmp_path / "three_rows.toml"
    p.write_text(text)
    return p


def design_of(spec):
    return design_from_dict(spec["design"], base_dir=spec["base_dir"])


@pytest.mark.parametrize("delays", [("42 ms", "0 ms", "17 ms"), ("0 ms", "0 ms", "0 ms")])
def test_rows_get_zero_delta_two_delta(tmp_path, delays):
    # By nominal delay (front 0, middle 17, back 42) or, all equal, by distance from the
    # face: the front row fires first either way.
    path = three_rows(tmp_path, delays)
    spec = make_spec(path, [("delay", "25 ms")], output=tmp_path / "out")
    d = design_of(spec)
    assert [h.name for h in d.holes] == ["back", "front", "middle"]
    assert [h.delay for h in d.holes] == pytest.approx([0.050, 0.0, 0.025], abs=1e-12)
    assert spec["values_si"] == [pytest.approx(0.025)]
    assert firing_groups(design_from_dict(read_toml(path), base_dir=tmp_path)) == [[1], [2], [0]]
    assert not (tmp_path / "out").exists()  # validating writes nothing


def test_holes_with_one_nominal_delay_fire_together(tmp_path):
    path = three_rows(tmp_path, ("17 ms", "0 ms", "17 ms"))
    d = design_of(make_spec(path, [("delay", "40ms")], output=tmp_path / "o"))
    assert [h.delay for h in d.holes] == pytest.approx([0.040, 0.0, 0.040])


def test_primer_keeps_its_offset_from_the_hole(tmp_path):
    path = three_rows(tmp_path, ("42 ms", "5 ms", "17 ms"), primer_delay="8 ms")
    d = design_of(make_spec(path, [("delay", "25 ms")], output=tmp_path / "o"))
    front = d.holes[1]
    assert front.delay == pytest.approx(0.0)
    assert front.primers[0].delay == pytest.approx(0.003)  # 8 ms - 5 ms + 0


def test_paths_units_and_wildcards(tmp_path):
    path = three_rows(tmp_path)
    spec = make_spec(path, [("holes[*].stemming.length", "2.5 m")], output=tmp_path / "o")
    assert [h.stemming.length for h in design_of(spec).holes] == [2.5, 2.5, 2.5]
    assert spec["values_si"] == [2.5]
    spec = make_spec(
        path, [("bench.height", "1200 cm"), ("holes[1].diameter", "89 mm")], output=tmp_path / "o"
    )
    assert spec["values_si"] == [pytest.approx(12.0), pytest.approx(0.089)]
    assert design_of(spec).holes[1].diameter == pytest.approx(0.089)
    raw = {"a": [{"b": 1}, {"b": 2}]}
    assert set_path(raw, "a[*].b", 5) == {"a": [{"b": 5}, {"b": 5}]} and raw["a"][0]["b"] == 1


@pytest.mark.parametrize(
    "param, value, field",
    [
        ("holes[7].stemming.length", "2 m", "holes[7].stemming.length"),
        ("bench.heigth", "12 m", "bench.heigth"),
        ("holes.0.length", 3, "holes.0.length"),
        ("bench.height.value", 3, "bench.height.value"),
        ("rock_tensile_strength", 3.0, "rock_tensile_strength"),
    ],
)
def test_bad_paths_name_the_parameter(tmp_path, param, value, field):
    with pytest.raises(InputError) as exc:
        make_spec(three_rows(tmp_path), [(param, value)], output=tmp_path / "o")
    assert exc.value.field == field


def test_bad_value_is_a_design_error(tmp_path):
    with pytest.raises(InputErrors) as exc:  # 11 m of stemming + 9.5 m charge > 13.2 m hole
        make_spec(
            three_rows(tmp_path), [("holes[0].stemming.length", "11 m")], output=tmp_path / "o"
        )
    assert exc.value.errors[0].field.startswith("holes[0]")


# -- a fake run_blast -------------------------------------------------------------------
def fake_run_blast(design, *, preset=None, output, progress=False, overrides=None):
    """Outcome a known function of the design: throw = 5 m + 100 m/s × (second - first
    row delay), slope = 40° − 200 °/s × that; writes summary.json like run_blast."""
    from rockblast.materials.library import get_material

    delays = sorted({h.delay for h in design.holes})
    dt = delays[1] - delays[0] if len(delays) > 1 else 0.0
    e0 = get_material(design.holes[0].charge.explosive, design.materials.library).eos.E0
    x = np.arange(0.0, 30.0, 1.0)
    summary = {
        "face": [
            {
                "name": m.name,
                "height_m": m.face_height,
                "burden_m": 3.0,
                "velocity_m_s": 10.0 + m.face_height,
                "response_time_ms": 20.0,
                "first_motion_ms": 10.0,
            }
            for m in design.monitors
            if m.kind == "cluster"
        ],
        "throw_m": 5.0 + 100.0 * dt,
        "flyrock": {"max_distance_m": 50.0 + 200 * dt, "max_speed_m_s": 30.0},
        "pile": {
            "slope_deg": 40.0 - 200.0 * dt,
            "range_m": 20.0,
            "max_height_m": 4.0,
            "profile": {
                "x_m": x.tolist(),
                "height_m": np.clip(4 - np.abs(x - 10 - 100 * dt) / 3, 0, None).tolist(),
            },
        },
        "particles": 1000,
        "steps": 10,
        "wall_s": 0.5,
        "preset": preset,
        "explosive_E0_Pa": e0,
    }
    return write_summary(output, summary)


@pytest.fixture
def fake_blast():
    return fake_run_blast


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        Client(cluster) as c,
    ):
        yield c


def test_energy_factor_scales_the_jwl_of_the_run(tmp_path, fake_blast):
    from rockblast.materials.library import get_material

    spec = make_spec(EL_ALJIBE, [("explosive_energy", 1.5)], output=tmp_path / "run")
    res = run_variant(spec, fake_blast)
    assert res["status"] == "ok", res.get("error")
    base = get_material("el_aljibe_emulsion").eos
    assert res["summary"]["explosive_E0_Pa"] == pytest.approx(1.5 * base.E0, rel=1e-12)
    lib = sorted((tmp_path / "_materials").glob("*.toml"))
    assert [p.name for p in lib] == ["run.toml"]
    m = get_material("el_aljibe_emulsion", (str(lib[0]),))
    for k in ("A", "B", "C", "E0"):
        assert getattr(m.eos, k) == pytest.approx(1.5 * getattr(base, k), rel=1e-12)
    for k in ("R1", "R2", "omega"):
        assert getattr(m.eos, k) == getattr(base, k)
    assert m.burn == get_material("el_aljibe_emulsion").burn


def test_sweep_writes_one_summary_per_variant(tmp_path, fake_blast, client):
    out = tmp_path / "sweep"
    table = sweep(
        three_rows(tmp_path),
        "delay",
        ["25 ms", "50ms", 0.075],
        output=out,
        client=client,
        runner=fake_blast,
    )
    labels = ["delay=25ms", "delay=50ms", "delay=0.075"]
    for lab in labels:
        assert json.loads((out / lab / "summary.json").read_text())["particles"] == 1000
    saved = json.loads((out / "sweep.json").read_text())
    assert saved == json.loads(json.dumps(table))
    rows = saved["rows"]
    assert [r["label"] for r in rows] == labels and saved["sweep"]["unit"] == "s"
    dt = np.array([0.025, 0.050, 0.075])
    assert [r["value"] for r in rows] == pytest.approx(dt)
    assert [r["throw_m"] for r in rows] == pytest.approx(5 + 100 * dt)
    assert [r["pile_slope_deg"] for r in rows] == pytest.approx(40 - 200 * dt)
    assert [r["flyrock_max_distance_m"] for r in rows] == pytest.approx(50 + 200 * dt)
    assert rows[0]["face_velocity_mean_m_s"] == pytest.approx(10 + (3 + 9) / 2)
    assert all(r["status"] == "ok" for r in rows)
    from PIL import Image

    assert Image.open(out / "sweep.png").size == (1560, 456)  # 13 x 3.8 in at 120 dpi


def test_failed_variant_is_reported_not_fatal(tmp_path, monkeypatch, client):
    def boom(design, **kw):
        if design.holes[0].stemming.length > 2.2:
            raise RuntimeError("solver blew up")
        return fake_run_blast(design, **kw)

    table = sweep(
        EL_ALJIBE,
        "holes[0].stemming.length",
        ["1.5 m", "2m", "2.4 m"],
        output=tmp_path / "s",
        client=client,
        runner=boom,
    )
    assert [r["status"] for r in table["rows"]] == ["ok", "ok", "failed"]
    assert "solver blew up" in table["rows"][2]["error"]
    assert table["sweep"]["failed"] == 1 and table["sweep"]["unit"] == "m"


# -- command line ----------------------------------------------------------------------
@pytest.mark.parametrize(
    "args",
    [
        ["--param", "bench.heigth=10m,12m"],
        ["--param", "holes[0].stemming.length=2m,11m"],  # the second variant is invalid
        ["--delay", "25ms,-5ms"],
        ["--delay", "25ms", "--param", "bench.height=10m"],
        ["--param", "bench.height"],
        ["--delay", "25ms", "--preset", "nope"],
    ],
)
def test_cli_bad_input_exits_2_and_writes_nothing(tmp_path, cli_group, fake_blast, args):
    out = tmp_path / "out"
    res = CliRunner().invoke(
        cli_group,
        ["sweep", str(three_rows(tmp_path)), *args, "--output", str(out)],
        obj={"runner": fake_blast},
    )
    assert res.exit_code == 2, res.output
    assert "error" in res.output.lower()
    assert not out.exists()


def test_cli_sweep_json(tmp_path, cli_group, fake_blast, client, monkeypatch):
    import importlib

    sw = importlib.import_module("rockblast.study.sweep")  # the module, not the function
    monkeypatch.setattr(sw, "_client", lambda scheduler, n, m: (client, None))
    out = tmp_path / "out"
    res = CliRunner().invoke(
        cli_group,
        [
            "sweep",
            str(three_rows(tmp_path)),
            "--delay",
            "25ms,50ms",
            "--preset",
            "quick",
            "--output",
            str(out),
            "--json",
        ],
        obj={"runner": fake_blast},
    )
    assert res.exit_code == 0, res.output
    got = json.loads(res.stdout)
    assert [r["value"] for r in got["rows"]] == pytest.approx([0.025, 0.05])
    assert got["sweep"]["preset"] == "quick"
    assert json.loads((out / "delay=25ms" / "summary.json").read_text())["preset"] == "quick"
