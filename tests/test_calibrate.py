"""Calibration against measured face velocities and response times, with a fake run_blast
whose outcome is a known smooth function of the parameters (never the solver)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from conftest import write_summary
from rockblast.errors import InputError
from rockblast.materials.library import get_material
from rockblast.study import calibrate, read_measurements

ROOT = Path(__file__).resolve().parents[1]
EL_ALJIBE = ROOT / "examples" / "el_aljibe.toml"
HEIGHTS = (9.72, 7.56, 6.52, 4.97, 3.02)
E0 = get_material("el_aljibe_emulsion").eos.E0
TRUE_K, TRUE_FT = 1.3, 0.14


def outcome(k, ft, heights=HEIGHTS):
    """Known face response: v grows as √k (the energy) and falls with ft*; the response
    time grows with ft* and falls slowly with k."""
    eta = np.asarray(heights) / 11.6
    v = (10 + 20 * eta * (1 - eta)) * np.sqrt(k) * (1 - 2 * (ft - 0.1))
    t = (20 + 3 * eta) * np.sqrt(ft / 0.1) * k**-0.2
    return v, t


def fake_run_blast(design, *, preset=None, output, progress=False, overrides=None):
    lib = design.materials.library
    k = get_material(design.holes[0].charge.explosive, lib).eos.E0 / E0
    ft = get_material(design.rock.material, lib).strength.ft_star
    face = [m for m in design.monitors if m.kind == "cluster"]  # not the gauges
    hs = [m.face_height for m in face]
    v, t = outcome(k, ft, hs)
    summary = {
        "face": [
            {"name": m.name, "height_m": h, "velocity_m_s": float(a), "response_time_ms": float(b)}
            for m, h, a, b in zip(face, hs, v, t, strict=True)
        ],
        "particles": 1,
        "steps": 1,
        "wall_s": 0.0,
    }
    return write_summary(output, summary)


@pytest.fixture
def fake_blast():
    return fake_run_blast


def measurements(tmp_path, heights=HEIGHTS, blank_time=()):
    v, t = outcome(TRUE_K, TRUE_FT, heights)
    lines = ["# measured by high-speed video", "height_m,velocity_m_s,response_time_ms"]
    for i, (h, a, b) in enumerate(zip(heights, v, t, strict=True)):
        lines.append(f"{h},{a:.6f}," + ("" if i in blank_time else f"{b:.6f}"))
    p = tmp_path / "face.csv"
    p.write_text("\n".join(lines) + "\n")
    return p


def test_read_measurements(tmp_path):
    m = read_measurements(measurements(tmp_path, blank_time=(1,)))
    assert m["height_m"].tolist() == list(HEIGHTS)
    assert np.isnan(m["response_time_ms"][1]) and np.isfinite(m["response_time_ms"][0])
    bad = tmp_path / "bad.csv"
    bad.write_text("height_m,velocity_m_s\n3.0,12\n4.0,fast\n")
    with pytest.raises(InputError) as exc:
        read_measurements(bad)
    assert exc.value.field.endswith("bad.csv:3:velocity_m_s")


def test_calibration_recovers_the_known_optimum(tmp_path, fake_blast):
    out = tmp_path / "cal"
    res = calibrate(
        EL_ALJIBE,
        measurements(tmp_path),
        [("explosive_energy", 0.6, 2.0), ("rock_tensile_strength", 0.05, 0.2)],
        output=out,
        max_runs=60,
        runner=fake_blast,
    )
    fitted = {p["name"]: p["fitted"] for p in res["parameters"]}
    assert fitted["explosive_energy"] == pytest.approx(TRUE_K, rel=0.01)
    assert fitted["rock_tensile_strength"] == pytest.approx(TRUE_FT, rel=0.01)
    assert res["velocity_mape_percent"] < 0.3 and res["response_time_mape_percent"] < 0.3
    assert res["runs"] <= 60 and res["kind"] == "calibration"
    assert "not a prediction" in res["note"]
    saved = json.loads((out / "calibration.json").read_text())
    assert saved["parameters"] == res["parameters"]
    md = (out / "calibration.md").read_text()
    assert md.startswith("# Calibration") and "not a prediction" in md
    # remaining error per measurement = (simulated - measured)/measured of the best run
    best = json.loads((Path(res["best_run"]) / "summary.json").read_text())
    v_meas = outcome(TRUE_K, TRUE_FT)[0]
    for e, f, vm in zip(res["errors"], best["face"], v_meas, strict=True):
        assert e["velocity_error_percent"] == pytest.approx(
            100 * (f["velocity_m_s"] - vm) / vm, abs=1e-4
        )


def test_calibration_at_a_bound_is_flagged(tmp_path, fake_blast):
    res = calibrate(
        EL_ALJIBE,
        measurements(tmp_path, blank_time=(0, 1, 2, 3, 4)),
        [("explosive_energy", 0.5, 1.1)],
        output=tmp_path / "c",
        max_runs=25,
        runner=fake_blast,
    )
    p = res["parameters"][0]
    assert p["at_bound"] and p["fitted"] == pytest.approx(1.1)  # the truth 1.3 is outside
    assert res["response_time_mape_percent"] is None


@pytest.mark.parametrize(
    "params, csv_heights",
    [
        (["explosive_energy:0.5"], HEIGHTS),  # no upper bound
        (["explosive_energy:1.5:0.5"], HEIGHTS),  # lower above upper
        (["rock_tensile_strength:0.05:3"], HEIGHTS),  # ft* > 1 is not an RHT value
        (["holes[0].charge.explosive:0.5:1"], HEIGHTS),  # not a numeric parameter
        (["explosive_energy:0.5:2"], (9.72, 8.0)),  # no monitor at 8 m
    ],
)
def test_cli_bad_input_exits_2_and_writes_nothing(
    tmp_path, cli_group, fake_blast, params, csv_heights
):
    out = tmp_path / "out"
    args = [
        "calibrate",
        str(EL_ALJIBE),
        "--measurements",
        str(measurements(tmp_path, csv_heights)),
        "--output",
        str(out),
    ]
    for p in params:
        args += ["--param", p]
    res = CliRunner().invoke(cli_group, args, obj={"runner": fake_blast})
    assert res.exit_code == 2, res.output
    assert not out.exists()


def test_cli_calibrate_json(tmp_path, cli_group, fake_blast):
    res = CliRunner().invoke(
        cli_group,
        [
            "calibrate",
            str(EL_ALJIBE),
            "--measurements",
            str(measurements(tmp_path)),
            "--param",
            "rock_tensile_strength:0.05:0.2",
            "--param",
            "explosive_energy:0.6:2",
            "--max-runs",
            "12",
            "--output",
            str(tmp_path / "c"),
            "--json",
        ],
        obj={"runner": fake_blast},
    )
    assert res.exit_code == 0, res.output
    got = json.loads(res.stdout)
    assert got["kind"] == "calibration" and got["runs"] == 12
    assert [p["name"] for p in got["parameters"]] == ["rock_tensile_strength", "explosive_energy"]
