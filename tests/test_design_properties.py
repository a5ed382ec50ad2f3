"""Random corruptions of the El Aljibe design always give InputErrors naming a field."""

from __future__ import annotations

import copy
import json
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rockblast.cli.main import cli
from rockblast.design import Design, design_from_dict, read_toml
from rockblast.errors import InputError, InputErrors
from rockblast.units import UNITS

ROOT = Path(__file__).resolve().parents[1]
BASE = read_toml(ROOT / "examples" / "el_aljibe.toml")
FAST = settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)

REQUIRED = [
    "bench",
    "bench.height",
    "bench.floor_in_front",
    "bench.rock_behind",
    "bench.rock_below",
    "rock",
    "rock.material",
    "holes",
    "holes[0].collar",
    "holes[0].diameter",
    "holes[0].charge",
    "holes[0].charge.explosive",
    "holes[0].stemming.material",
    "holes[0].stemming.length",
    "resolution",
    "resolution.spacing",
    "resolution.presets.quick.spacing",
    "run",
    "run.end_time",
    "run.output_interval",
    "monitors[2].kind",
    "monitors[3].name",
]
POSITIVE_LENGTHS = [
    "bench.height",
    "bench.rock_behind",
    "bench.rock_below",
    "holes[0].diameter",
    "holes[0].length",
    "holes[0].charge.length",
    "holes[0].stemming.length",
    "resolution.spacing",
    "resolution.presets.quick.spacing",
    "monitors[0].radius",
]
TABLES = [
    "",
    "bench",
    "rock",
    "holes[0]",
    "holes[0].charge",
    "holes[0].stemming",
    "holes[0].primers[0]",
    "timing",
    "resolution",
    "resolution.presets.quick",
    "resolution.presets.graded.refinement",
    "boundaries",
    "run",
    "monitors[1]",
]


def _parse(path: str) -> list:
    keys: list = []
    for part in path.split(".") if path else []:
        name, *idx = part.split("[")  # "a[0][1]" -> "a", "0]", "1]"
        keys.append(name)
        keys.extend(int(i.rstrip("]")) for i in idx)
    return keys


def _get(d, path: str):
    for k in _parse(path):
        d = d[k]
    return d


def _parent(d, path: str):
    keys = _parse(path)
    for k in keys[:-1]:
        d = d[k]
    return d, keys[-1]


def _outcome(data) -> list[InputError] | None:
    """None for a valid design, else the errors; anything else fails the test."""
    try:
        design = design_from_dict(data)
    except InputErrors as exc:
        for e in exc.errors:
            assert isinstance(e, InputError)
            assert isinstance(e.field, str) and e.field and e.reason
            assert e.field in str(e)
        return exc.errors
    assert isinstance(design, Design)
    return None


@FAST
@given(path=st.sampled_from(REQUIRED))
def test_deleting_a_required_key(path):
    data = copy.deepcopy(BASE)
    parent, key = _parent(data, path)
    del parent[key]
    errors = _outcome(data)
    assert errors is not None
    assert any(e.field == path for e in errors), [str(e) for e in errors]


@FAST
@given(
    table=st.sampled_from(TABLES),
    key=st.from_regex(r"zz_[a-z]{1,8}", fullmatch=True),
    value=st.one_of(st.integers(), st.text(max_size=5), st.floats(allow_nan=False)),
)
def test_unknown_key(table, key, value):
    data = copy.deepcopy(BASE)
    _get(data, table)[key] = value
    errors = _outcome(data)
    field = f"{table}.{key}" if table else key
    hit = [e for e in errors if e.field == field]
    assert hit and "unknown key" in hit[0].reason


@FAST
@given(
    path=st.sampled_from(POSITIVE_LENGTHS),
    x=st.floats(min_value=1e-6, max_value=1e6),
    unit=st.sampled_from(["", " m", " mm"]),
)
def test_negative_length(path, x, unit):
    data = copy.deepcopy(BASE)
    parent, key = _parent(data, path)
    parent[key] = f"-{x}{unit}" if unit else -x
    errors = _outcome(data)
    assert any(e.field == path and "positive" in e.reason for e in errors)


@FAST
@given(
    path=st.sampled_from(POSITIVE_LENGTHS),
    x=st.floats(min_value=0.01, max_value=100),
    unit=st.one_of(
        st.sampled_from(["ms", "GPa", "kg", "deg", "m/s", "furlongz", "mmm"]),
        st.from_regex(r"[a-zA-Z%/]{1,6}", fullmatch=True),
    ),
)
def test_garbage_unit(path, x, unit):
    if UNITS.get(unit, (None, None))[1] == "length":
        return  # a real length unit (pint knows furlongs, mils, "Mm"): that is not garbage
    data = copy.deepcopy(BASE)
    parent, key = _parent(data, path)
    parent[key] = f"{x} {unit}"
    errors = _outcome(data)
    assert any(e.field == path for e in errors), [str(e) for e in errors]


@FAST
@given(
    path=st.sampled_from(
        POSITIVE_LENGTHS
        + ["holes[0].inclination", "run.end_time", "holes[0].delay", "bench.face_angle"]
    ),
    value=st.one_of(
        st.booleans(),
        st.lists(st.integers(), max_size=3),
        st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
        st.text(min_size=1, max_size=8).filter(lambda s: not s[0].isdigit()),
    ),
)
def test_wrong_type(path, value):
    data = copy.deepcopy(BASE)
    parent, key = _parent(data, path)
    parent[key] = value
    errors = _outcome(data)
    assert errors is not None and any(e.field == path for e in errors)


ABSURD = st.one_of(
    st.tuples(
        st.just("holes[0].collar"),
        st.lists(st.floats(-1e4, 1e4, allow_nan=False), min_size=2, max_size=2),
    ),
    st.tuples(st.just("holes[0].length"), st.floats(23.5, 1e5)),  # below the domain
    st.tuples(st.just("holes[0].inclination"), st.floats(60, 180)),
    st.tuples(st.just("bench.height"), st.floats(1e-6, 1.0)),
    st.tuples(st.just("holes[0].charge.length"), st.floats(10.41, 1e4)),
)


@FAST
@given(change=ABSURD)
def test_absurd_geometry(change):
    path, value = change
    data = copy.deepcopy(BASE)
    parent, key = _parent(data, path)
    parent[key] = value
    errors = _outcome(data)
    assert errors is not None
    assert any(e.field.startswith(("holes[0]", "bench", "monitors")) for e in errors)


JSONISH = st.recursive(
    st.one_of(
        st.none(),
        st.booleans(),
        st.integers(),
        st.floats(allow_nan=True, allow_infinity=True),
        st.text(),
    ),
    lambda inner: (
        st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=4), inner, max_size=3)
    ),
    max_leaves=6,
)


def _paths(d, prefix=""):
    out = [prefix] if prefix else []
    if isinstance(d, dict):
        for k, v in d.items():
            out += _paths(v, f"{prefix}.{k}" if prefix else k)
    elif isinstance(d, list):
        for i, v in enumerate(d):
            out += _paths(v, f"{prefix}[{i}]")
    return out


@settings(max_examples=150, deadline=None)
@given(path=st.sampled_from(_paths(BASE)), value=JSONISH)
def test_any_value_anywhere_never_crashes(path, value):
    data = copy.deepcopy(BASE)
    parent, key = _parent(data, path)
    parent[key] = value
    _outcome(data)


# -- the CLI on malformed files ------------------------------------------------------------

MALFORMED = {
    "syntax.toml": "[bench\n",
    "unknown.toml": (ROOT / "examples" / "el_aljibe.toml").read_text() + "\nfoo = 1\n",
    "unit.toml": (ROOT / "examples" / "el_aljibe.toml")
    .read_text()
    .replace('diameter = "89 mm"', 'diameter = "89 kg"'),
    "binary.toml": "\udcff",
}


@pytest.mark.parametrize("name", sorted(MALFORMED))
def test_cli_malformed_file(tmp_path, monkeypatch, name):
    monkeypatch.chdir(tmp_path)
    text = MALFORMED[name]
    if name == "binary.toml":
        (tmp_path / name).write_bytes(b"\xff\xfe\x00bench")
    else:
        (tmp_path / name).write_text(text)
    res = CliRunner().invoke(cli, ["check", name, "--json"])
    assert res.exit_code == 2
    assert "Traceback" not in res.stderr + res.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]
    # with --json the error is itself the one JSON object on stdout (issue 16)
    obj = json.loads(res.stdout)
    assert obj["error"]["exit_status"] == 2 and obj["error"]["count"] == len(obj["errors"]) > 0
    assert all(e["field"] and e["reason"] for e in obj["errors"])
    res = CliRunner().invoke(cli, ["check", name])  # without: messages on stderr
    assert res.exit_code == 2 and res.stdout == "" and res.stderr.startswith("error: ")


def test_cli_subprocess_exit_status(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(MALFORMED["unit.toml"])
    res = subprocess.run(
        [sys.executable, "-m", "rockblast", "check", "bad.toml"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert res.returncode == 2
    assert "holes[0].diameter" in res.stderr and "mass" in res.stderr
    assert "Traceback" not in res.stderr and res.stdout == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


@FAST
@given(
    x=st.floats(-12.0, -1.0),
    dia=st.floats(0.05, 0.3),
    sub=st.floats(0.0, 2.0),
    stem=st.floats(0.5, 4.0),
    frac=st.floats(0.1, 1.0),
    spacing=st.floats(1.0, 8.0),
)
def test_vertical_bench_quantities_match_hand_formulas(x, dia, sub, stem, frac, spacing):
    """Vertical face and hole: burden -x above the floor, Q = rho pi d^2/4 L,
    PF = Q/(B S H)."""
    data = copy.deepcopy(BASE)
    data["bench"].pop("face_profile", None)
    data["bench"].update(face_angle=90, spacing=spacing)
    L = 11.6 + sub
    charge = frac * (L - stem)
    data["holes"][0] = {
        "collar": [x, 11.6],
        "diameter": dia,
        "subdrill": sub,
        "charge": {"explosive": "el_aljibe_emulsion", "length": charge},
        "stemming": {"material": "el_aljibe_stemming", "length": stem},
    }
    from rockblast.design import blast_summary

    s = blast_summary(design_from_dict(data))
    Q = 1177.5 * 3.141592653589793 * dia**2 / 4 * charge
    assert s["burden_toe_m"][0] == pytest.approx(-x, rel=1e-9)
    y_top = charge - sub  # elevation of the charge top; below the floor the toe is nearest
    min_burden = -x if y_top >= 0 else (x * x + y_top * y_top) ** 0.5
    assert s["burden_charge_min_m"][0] == pytest.approx(min_burden, rel=1e-9)
    assert s["charge_mass_kg"][0] == pytest.approx(Q, rel=1e-9)
    assert s["powder_factor_kg_m3"][0] == pytest.approx(Q / (-x * spacing * 11.6), rel=1e-6)
    top_burden = -x if y_top >= 0 else min_burden
    assert s["stemming_ratio"][0] == pytest.approx(stem / top_burden, rel=1e-9)
    assert s["unfilled_length_m"][0] == pytest.approx(L - stem - charge, abs=1e-9)
