"""``rockblast flyrock`` and ``rockblast fit-track`` through the command line."""

import json
import math

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from rockblast.ballistics import model_path
from rockblast.cli.main import cli

G = 9.81
KEYS = {
    "range_m",
    "landing_x_m",
    "landing_y_m",
    "time_of_flight_s",
    "impact_speed_m_s",
    "max_height_m",
    "drag",
}


def run(args):
    return CliRunner().invoke(cli, args)


def test_flyrock_no_drag_json_is_the_parabola():
    res = run(
        ["flyrock", "--speed", "20", "--angle", "35", "--height", "10 m", "--no-drag", "--json"]
    )
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert KEYS <= set(out) and out["drag"] is False
    s, c = math.sin(math.radians(35)), math.cos(math.radians(35))
    x = 20 * c * (20 * s + math.sqrt(400 * s * s + 2 * G * 10)) / G
    assert out["range_m"] == pytest.approx(x, rel=1e-9)
    assert out["landing_y_m"] == pytest.approx(0.0, abs=1e-9)
    assert out["max_height_m"] == pytest.approx(10 + (20 * s) ** 2 / (2 * G), rel=1e-9)


def test_flyrock_with_drag_writes_a_run_folder(tmp_path):
    out_dir = tmp_path / "run"
    res = run(
        [
            "flyrock",
            "--speed",
            "30 m/s",
            "--angle",
            "40",
            "--height",
            "5",
            "--diameter",
            "100 mm",
            "--density",
            "2.7 g/cm3",
            "--drag-coefficient",
            "0.8",
            "--ground",
            "-5,0;20,0;20,-10;300,-10",
            "--output",
            str(out_dir),
            "--json",
        ]
    )
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["drag"] is True
    # k = 3 ρ_air C_D/(2 ρ d) = 3·1.2·0.8/(2·2700·0.1) = 5.3333e-3 1/m.
    assert out["drag_factor_per_m"] == pytest.approx(5.3333e-3, rel=1e-4)
    assert out["landing_y_m"] == pytest.approx(-10.0, abs=1e-9)
    s, c = math.sin(math.radians(40)), math.cos(math.radians(40))
    vacuum = 30 * c * (30 * s + math.sqrt(900 * s * s + 2 * G * 15)) / G
    assert 20 < out["range_m"] < vacuum
    for name in ("manifest.json", "summary.json", "trajectory.png", "trajectory.h5"):
        assert (out_dir / name).is_file()
    assert json.loads((out_dir / "summary.json").read_text())["range_m"] == out["range_m"]
    with h5py.File(out_dir / "trajectory.h5") as f:
        assert f["x"][-1] == pytest.approx(out["landing_x_m"], rel=1e-9)
        assert f["t"][-1] == pytest.approx(out["time_of_flight_s"], rel=1e-12)


@pytest.mark.parametrize(
    "args",
    [
        [
            "--speed",
            "20",
            "--angle",
            "35",
            "--height",
            "10",
            "--diameter",
            "-0.2",
            "--density",
            "2700",
        ],
        ["--speed", "20", "--angle", "95", "--height", "10", "--no-drag"],
        ["--speed", "20", "--angle", "35", "--height", "-3", "--no-drag"],
        ["--speed", "-1", "--angle", "35", "--height", "10", "--no-drag"],
        ["--speed", "20", "--angle", "35", "--height", "10"],
        ["--speed", "20", "--angle", "35", "--height", "10", "--diameter", "0.2"],
        ["--speed", "20", "--angle", "35", "--height", "10", "--no-drag", "--diameter", "0.2"],
        ["--speed", "20 kg", "--angle", "35", "--height", "10", "--no-drag"],
        ["--speed", "20", "--angle", "35", "--height", "10", "--no-drag", "--ground", "0,0;-1,1"],
    ],
)
def test_flyrock_bad_input_exit_2_and_no_files(tmp_path, args):
    out_dir = tmp_path / "run"
    res = run(["flyrock", *args, "--output", str(out_dir), "--json"])
    assert res.exit_code == 2, res.output
    # with --json the error is the one JSON object on stdout (issue 16)
    assert json.loads(res.stdout)["errors"] and res.stderr == ""
    assert not out_dir.exists()


def _write_track(path, seed=0, n=20, noise=0.02):
    t = 0.05 * np.arange(n)
    p = model_path(t, 0.0, 4.0, 15.0, 10.0, 0.0)[0]
    rng = np.random.default_rng(seed)
    z, y = p[:, 0] + rng.normal(0, noise, n), p[:, 1] + rng.normal(0, noise, n)
    np.savetxt(path, np.column_stack([t, z, y]), delimiter=",", header="t,z,y", comments="")
    return t, z, y


def test_fit_track_json_and_run_folder(tmp_path):
    track = tmp_path / "track.csv"
    _write_track(track)
    out_dir = tmp_path / "fit"
    res = run(["fit-track", str(track), "--fit-launch", "--output", str(out_dir), "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["vz0_m_s"] == pytest.approx(15.0, rel=0.02)
    assert out["vy0_m_s"] == pytest.approx(10.0, rel=0.02)
    assert abs(out["speed_m_s"] - math.hypot(15, 10)) < 3 * out["sigma_speed_m_s"]
    for name in ("manifest.json", "summary.json", "fit.png", "fit.h5"):
        assert (out_dir / name).is_file()


def test_fit_track_through_video_targets(tmp_path):
    t, z, y = _write_track(tmp_path / "real.csv", noise=0.0)
    a, b = np.array([320.0, 240.0]), np.array([[30.0, 1.5], [-2.0, -28.0]])
    uc, vc = a[:, None] + b @ np.vstack([z, y])
    np.savetxt(
        tmp_path / "video.csv",
        np.column_stack([t, uc, vc]),
        delimiter=",",
        header="t,uc,vc",
        comments="",
    )
    zr, yr = np.array([0.0, 12.0, 3.0, 9.0]), np.array([0.0, 1.0, 7.0, 5.0])
    tu, tv = a[:, None] + b @ np.vstack([zr, yr])
    np.savetxt(
        tmp_path / "targets.csv",
        np.column_stack([tu, tv, zr, yr]),
        delimiter=",",
        header="uc,vc,zr,yr",
        comments="",
    )
    res = run(
        [
            "fit-track",
            str(tmp_path / "video.csv"),
            "--targets",
            str(tmp_path / "targets.csv"),
            "--json",
        ]
    )
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["vz0_m_s"] == pytest.approx(15.0, rel=1e-8)
    assert out["vy0_m_s"] == pytest.approx(10.0, rel=1e-8)


def test_fit_track_bad_input(tmp_path):
    out_dir = tmp_path / "fit"
    missing = run(["fit-track", str(tmp_path / "nope.csv"), "--output", str(out_dir)])
    bad_cols = tmp_path / "cols.csv"
    bad_cols.write_text("time,x,y\n0,0,0\n0.05,1,1\n0.1,2,1.5\n")
    few = tmp_path / "few.csv"
    few.write_text("t,z,y\n0,0,0\n0.05,1,1\n")
    text = tmp_path / "text.csv"
    text.write_text("t,z,y\n0,0,0\n0.05,one,1\n0.1,2,1\n")
    for res in (
        missing,
        run(["fit-track", str(bad_cols), "--output", str(out_dir)]),
        run(["fit-track", str(few), "--output", str(out_dir)]),
    ):
        assert res.exit_code == 2, res.output
        assert "error" in res.stderr and res.stdout == ""
    res = run(["fit-track", str(text), "--output", str(out_dir), "--json"])
    assert res.exit_code == 2, res.output
    assert json.loads(res.stdout)["errors"] and res.stderr == ""  # one JSON object (issue 16)
    assert not out_dir.exists()
