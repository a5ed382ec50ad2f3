"""Extreme and non-finite inputs: an error naming the field (exit 2) or a result, never a
traceback.

The property test puts extreme values into every numeric field of the documented example
design (docs/design-format.md) and validates it the way ``rockblast check`` does; the
CLI tests run the specific cases of issue 18 as subprocesses or through click's runner.
"""

from __future__ import annotations

import copy
import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rockblast.cli.main import cli
from rockblast.design import blast_summary, design_from_dict
from rockblast.design.resources import BYTES_PER_PARTICLE, estimate, require_fits
from rockblast.errors import InputError, InputErrors
from rockblast.io.runfolder import dumps

ROOT = Path(__file__).resolve().parents[1]
DOC = (ROOT / "docs" / "design-format.md").read_text()
EXAMPLE = tomllib.loads(DOC.split("```toml", 1)[1].split("```", 1)[0])

TINY = """
name = "tiny"
[bench]
height = "4 m"
face_angle = "80 deg"
floor_in_front = "1 m"
rock_behind = "4 m"
rock_below = "2 m"
spacing = "2 m"
[rock]
material = "el_aljibe_rock"
[[holes]]
collar = ["-2.0 m", "4 m"]
diameter = "89 mm"
length = "4.5 m"
[holes.charge]
explosive = "el_aljibe_emulsion"
length = "3 m"
[holes.stemming]
material = "el_aljibe_stemming"
length = "1.5 m"
[resolution]
spacing = "200 mm"
loading = "borehole_pressure"
[run]
end_time = "2 ms"
output_interval = "1 ms"
"""


def _numeric_paths(node, path=()):
    """Paths to every number, or string starting with a number, in a design dict."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _numeric_paths(v, (*path, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _numeric_paths(v, (*path, i))
    elif isinstance(node, bool):
        return
    elif isinstance(node, int | float):
        yield path
    elif isinstance(node, str) and node[:1] in "-+.0123456789":
        yield path


PATHS = sorted(_numeric_paths(EXAMPLE), key=str)


def _unit(value) -> str:
    return value.split(None, 1)[1] if isinstance(value, str) and " " in value else ""


def _get(d, path):
    for k in path:
        d = d[k]
    return d


def _put(d, path, value):
    d = copy.deepcopy(d)
    node = d
    for k in path[:-1]:
        node = node.setdefault(k, {}) if isinstance(node, dict) else node[k]
    node[path[-1]] = value
    return d


EXTREME_TEXT = [
    "1e400",
    "-1e400",
    "1e-400",
    "1e308",
    "-1e308",
    "1e300",
    "0",
    "-0",
    "-1",
    "1e6",
    "1e-12",
    "nan",
    "inf",
    "1e309 km",
    "1e300 mm",
    "9e15",
]
numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e-300, -1e-300, 1e300, -1e300, 1e15, 1e-9, -1.0]),
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
)


def _check_like(data, refused: list | None = None) -> dict | None:
    """What ``rockblast check`` does with a design dict: the summary, or None when the
    design is refused with InputError(s) (exit 2; their fields go to ``refused``).
    Anything else propagates (a bug)."""
    try:
        d = design_from_dict(data)
        require_fits(d)
        summary = blast_summary(d)
    except (InputError, InputErrors) as exc:
        errs = exc.errors if isinstance(exc, InputErrors) else [exc]
        assert errs and all(e.field for e in errs)
        if refused is not None:
            refused += [e.field for e in errs]
        return None
    json.loads(dumps(summary))  # what --json prints (non-finite numbers must not break it)
    return summary


def _dotted(path) -> str:
    return "".join(f"[{k}]" if isinstance(k, int) else f".{k}" for k in path).lstrip(".")


NON_FINITE_TEXT = {"1e400", "-1e400", "nan", "inf", "1e309 km"}


def _non_finite(value) -> bool:
    if isinstance(value, float):
        return not math.isfinite(value)
    return isinstance(value, str) and (
        value in NON_FINITE_TEXT or value.split(" ")[0] in NON_FINITE_TEXT
    )


@settings(
    max_examples=600, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(
    path=st.sampled_from(PATHS),
    number=numbers,
    text=st.sampled_from(EXTREME_TEXT),
    how=st.sampled_from(["number", "text", "text_unit"]),
)
def test_every_numeric_field_extreme_values_never_traceback(path, number, text, how):
    original = _get(EXAMPLE, path)
    value = {"number": number, "text": text, "text_unit": f"{text} {_unit(original)}".strip()}[how]
    refused: list[str] = []
    summary = _check_like(_put(EXAMPLE, path, value), refused)
    if _non_finite(value):  # refused where it is read: the error names this very field
        assert summary is None and _dotted(path) in refused, (value, refused)
    if summary is not None:  # accepted: what check reports is finite where it is a number
        for key in (
            "total_charge_mass_kg",
            "particle_count_estimate",
            "memory_estimate_bytes",
            "run_time_estimate_s",
        ):
            assert math.isfinite(summary[key]), key


def test_the_example_itself_passes():
    assert _check_like(EXAMPLE) is not None
    assert len(PATHS) > 60  # every numeric field of the documented example is drawn from


@pytest.mark.parametrize(
    "field, value, named",
    [
        (("bench", "height"), "1e400", "bench.height"),
        (("bench", "height"), "1e6 m", "bench.height"),
        (("holes", 0, "diameter"), "1e300 m", "holes[0].diameter"),
        (("timing", "seed"), -1, "timing.seed"),
        (("holes", 0, "charge", "density"), 1e10, "holes[0].charge.density"),
        (("holes", 0, "charge", "density"), 1e15, "holes[0].charge.density"),
        (("resolution", "spacing"), "0.1 mm", "resolution.spacing"),
        (("run", "end_time"), "1e400 s", "run.end_time"),
    ],
)
def test_issue_cases_are_refused_naming_the_field(field, value, named):
    data = tomllib.loads(TINY)
    data = _put(data, field, value)
    with pytest.raises((InputError, InputErrors)) as exc:
        d = design_from_dict(data)
        require_fits(d)
    errs = exc.value.errors if isinstance(exc.value, InputErrors) else [exc.value]
    assert [e.field for e in errs] == [named], [str(e) for e in errs]


def test_memory_estimate_covers_the_particle_state():
    """BYTES_PER_PARTICLE must exceed what the solver's state arrays hold per particle
    (RHT internal variables included): the estimate is a bound, not a guess."""
    from rockblast.materials.strength.rht import NSV_RHT
    from rockblast.sph.state import ParticleState

    for dim in (2, 3):
        s = ParticleState(dim, 1000, NSV_RHT)
        per = sum(v.nbytes for v in vars(s).values() if isinstance(v, np.ndarray)) / 1000
        assert per < 0.75 * BYTES_PER_PARTICLE[dim], (dim, per)


def test_time_step_estimate_matches_the_solver_cfl():
    """dt = 0.3 · 1.3 h / c_p: for El Aljibe rock at 100 mm the solver takes 5.58 µs
    (measured at build, borehole pressure); the estimate must agree within 5 %."""
    d = design_from_dict(tomllib.loads(TINY.replace('"200 mm"', '"100 mm"')))
    est = estimate(d)
    assert est["time_step_s"] == pytest.approx(5.58e-6, rel=0.05)
    assert est["steps"] == math.ceil(2e-3 / est["time_step_s"])


def test_charge_density_changes_the_borehole_pressure():
    """The density override is used by the borehole load: at the explosion state (V = 1)
    the pressure scales as ρ/ρ_lib (same specific energy, assembly.charges)."""
    from rockblast.assembly import build_case
    from rockblast.assembly.loads import borehole_load
    from rockblast.materials.library import get_material

    rho_lib = get_material("el_aljibe_emulsion").density
    p = {}
    for rho in (None, 1000.0, 1400.0):
        data = tomllib.loads(TINY)
        if rho is not None:
            data["holes"][0]["charge"]["density"] = rho
        case = build_case(design_from_dict(data), loading="borehole_pressure")
        load = borehole_load(case)
        p[rho] = float(load.hole_pressure(np.ones(1), np.ones(1))[0])
    assert p[None] == pytest.approx(2.016e9, rel=2e-3)  # the explosion pressure (docs)
    for rho in (1000.0, 1400.0):
        assert p[rho] / p[None] == pytest.approx(rho / rho_lib, rel=1e-12)


# -- the CLI, in-process ---------------------------------------------------------------------
def _invoke(args, tmp_path=None):
    res = CliRunner().invoke(cli, args, catch_exceptions=True)
    if res.exception is not None and not isinstance(res.exception, SystemExit):
        raise AssertionError(f"traceback for {args}: {res.exception!r}\n{res.output}")
    return res


def _design_file(tmp_path, text=TINY, name="d.toml", prefix=b""):
    p = tmp_path / name
    p.write_bytes(prefix + text.encode())
    return p


@pytest.mark.parametrize(
    "edit, named",
    [
        (('height = "4 m"', 'height = "1e400"'), "bench.height"),
        (('height = "4 m"', "height = inf"), "bench.height"),
        (('height = "4 m"', "height = nan"), "bench.height"),
        (('spacing = "200 mm"', 'spacing = "0.1 mm"'), "resolution.spacing"),
        (('diameter = "89 mm"', 'diameter = "1e300 m"'), "holes[0].diameter"),
        (("[run]", "[timing]\nseed = -1\n[run]"), "timing.seed"),
    ],
)
def test_check_exits_2_naming_the_field(tmp_path, edit, named):
    res = _invoke(["check", str(_design_file(tmp_path, TINY.replace(*edit)))])
    assert res.exit_code == 2
    assert f"error: {named}:" in res.output


def test_check_reports_the_estimate_and_accepts_a_bom(tmp_path):
    res = _invoke(["check", "--json", str(_design_file(tmp_path, prefix=b"\xef\xbb\xbf"))])
    assert res.exit_code == 0, res.output
    r = json.loads(res.output)
    assert 0 < r["memory_estimate_bytes"] < r["machine_memory_bytes"]
    assert r["particle_count_estimate"] == pytest.approx(721, rel=0.01)


def test_density_far_from_the_library_warns_with_the_range(tmp_path):
    text = TINY.replace('length = "3 m"', 'length = "3 m"\ndensity = "2000 kg/m3"')
    r = json.loads(_invoke(["check", "--json", str(_design_file(tmp_path, text))]).output)
    assert any("0.7-1.3 x" in w and "charge density 2000" in w for w in r["warnings"])


@pytest.mark.parametrize(
    "args, field",
    [
        (["--speed", "1e200", "--angle", "30", "--height", "0", "--no-drag"], "--speed"),
        (
            [
                "--speed",
                "10",
                "--angle",
                "30",
                "--height",
                "0",
                "--diameter",
                "1e-12",
                "--density",
                "2600",
            ],
            "--diameter",
        ),
        (["--speed", "10", "--angle", "30", "--height", "1e400", "--no-drag"], "--height"),
    ],
)
def test_flyrock_out_of_range_exits_2(args, field):
    res = _invoke(["flyrock", *args])
    assert res.exit_code == 2 and f"error: {field}:" in res.output


@pytest.mark.parametrize("drag", [["--no-drag"], ["--diameter", "0.1", "--density", "2600"]])
def test_flyrock_from_rest_on_the_ground_lands_at_once(drag):
    res = _invoke(["flyrock", "--speed", "0", "--angle", "0", "--height", "0", "--json", *drag])
    r = json.loads(res.output)
    assert r["landed"] and r["range_m"] < 1e-12 and r["time_of_flight_s"] < 1e-12


def test_fit_track_with_huge_values_exits_2_without_lapack_output(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("t,z,y\n0,0,0\n0.1,1e300,1e300\n0.2,2e300,1.5e300\n0.3,3e300,1e300\n")
    res = subprocess.run(
        [sys.executable, "-m", "rockblast", "fit-track", str(p)],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert res.returncode == 2 and res.stdout == ""
    assert "track.z: must lie between" in res.stderr


ELASTIC = "*MAT_ELASTIC\n$ MID RO E PR\n1,2.65,{E},{PR}\n*END\n"
HE = "*MAT_HIGH_EXPLOSIVE_BURN\n1,1.2,{D},0.1\n*EOS_JWL\n1,{A},0.1,4.5,1.5,0.3,0.05,1.0\n*END\n"


@pytest.mark.parametrize(
    "text, field",
    [
        ("*MAT_ELASTIC\n1,2.65,,0.25\n*END\n", "MID 1.E"),
        (ELASTIC.format(E="0.5", PR="0.5"), "MID 1.PR"),
        (ELASTIC.format(E="0.5", PR="1e400"), "MAT_ELASTIC.PR"),
        (HE.format(D="0.55", A=""), "EOS_JWL 1.A"),
        (HE.format(D="5.5", A="3.0"), "MID 1.D"),  # 55 km/s in g-cm-us
    ],
)
def test_materials_import_bad_cards_exit_2(tmp_path, text, field):
    p = tmp_path / "cards.k"
    p.write_text(text)
    res = _invoke(["materials", "import", str(p), "--units", "g-cm-us"])
    assert res.exit_code == 2, res.output
    assert field in res.output


def test_binary_files_exit_2(tmp_path):
    blob = tmp_path / "blob.toml"
    blob.write_bytes(bytes(range(256)) * 4)
    res = _invoke(["materials", "list", "--library", str(blob)])
    assert res.exit_code == 2 and "not a UTF-8" in res.output
    csv = tmp_path / "blob.csv"
    csv.write_bytes(bytes(range(256)) * 4)
    from rockblast.study import read_measurements

    with pytest.raises(InputError, match="not a UTF-8"):
        read_measurements(csv)


def test_material_test_confinement_out_of_range_exits_2():
    for value in ("1e400", "1e20"):
        res = _invoke(
            ["material-test", "el_aljibe_rock", "--path", "triaxial", "--confinement", value]
        )
        assert res.exit_code == 2 and "error: --confinement:" in res.output


def test_sweep_refuses_a_negative_delay_on_one_hole(tmp_path):
    from rockblast.study.sweep import sweep_specs

    with pytest.raises(InputError, match="between 0 and"):
        sweep_specs(_design_file(tmp_path), "delay", ["-25ms"], output=tmp_path / "s")


def test_calibrate_without_a_comparable_run_finds_no_optimum(tmp_path, monkeypatch):
    from conftest import write_summary
    from rockblast.study import calibrate

    def no_face(design, *, preset=None, output, progress=False, overrides=None):
        face = [
            {
                "name": m.name,
                "height_m": m.face_height,
                "velocity_m_s": None,
                "response_time_ms": None,
            }
            for m in design.monitors
            if m.kind == "cluster"
        ]
        return write_summary(output, {"face": face, "particles": 1, "steps": 1, "wall_s": 0.0})

    meas = tmp_path / "m.csv"
    meas.write_text("height_m,velocity_m_s\n9.72,20\n3.02,12\n")
    res = calibrate(
        ROOT / "examples" / "el_aljibe.toml",
        meas,
        [("explosive_energy", 0.6, 2.0)],
        output=tmp_path / "c",
        max_runs=4,
        runner=no_face,
    )
    assert res["optimum_found"] is False and res["best_run"] is None
    assert all(p["fitted"] is None for p in res["parameters"])
    assert "no optimum" in (tmp_path / "c" / "calibration.md").read_text()


def test_run_end_time_1e400_exits_2_before_writing(tmp_path):
    out = tmp_path / "run"
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "rockblast",
            "run",
            str(_design_file(tmp_path)),
            "--end-time",
            "1e400",
            "--output",
            str(out),
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert res.returncode == 2 and "--end-time: must be a finite number" in res.stderr
    assert not out.exists()
