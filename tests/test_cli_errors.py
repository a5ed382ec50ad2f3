"""How bad input is reported (issue 16): near-miss names get a suggestion, a design's
independent errors come all at once, and with --json the error is one JSON object on
stdout; the exit status is 2 either way."""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from rockblast.cli.main import cli
from rockblast.errors import did_you_mean, near_names

ROOT = Path(__file__).resolve().parents[1]
MINIMAL = (ROOT / "examples" / "minimal.toml").read_text()


@pytest.mark.parametrize(
    ("name", "candidates", "near"),
    [
        ("ANFO", ["anfo", "tnt", "petn"], ["anfo"]),
        ("Mong-Son ANFO", ["mong_son_anfo", "anfo"], ["mong_son_anfo"]),
        ("end_tme", ["end_time", "output_interval"], ["end_time"]),
        ("quik", ["default", "quick"], ["quick"]),
        ("granite", ["anfo", "tnt"], []),
    ],
)
def test_near_names(name, candidates, near):
    assert near_names(name, candidates) == near
    assert (did_you_mean(name, candidates) == "") == (not near)


def _check(tmp_path, text, *extra):
    p = tmp_path / "d.toml"
    p.write_text(text)
    return CliRunner().invoke(cli, ["check", str(p), *extra])


def test_independent_errors_come_at_once(tmp_path):
    """A unit error (bench), an unknown key (run) and two misspelt materials (rock, hole) are
    independent: all four are named in one go, each with its fix."""
    text = (
        MINIMAL.replace('height = "12 m"', 'height = "12 mx"')
        .replace('end_time = "1 s"', 'end_time = "1 s"\nend_tme = "1 s"')
        .replace('material = "mong_son_limestone"', 'material = "Mong_Son_Limestone"')
        .replace('explosive = "mong_son_anfo"', 'explosive = "ANFO"')
    )
    res = _check(tmp_path, text, "--json")
    assert res.exit_code == 2 and res.stderr == ""
    obj = json.loads(res.stdout)
    assert obj["error"]["exit_status"] == 2 and obj["error"]["count"] == 4
    got = {e["field"]: e for e in obj["errors"]}
    assert set(got) == {
        "bench.height",
        "run.end_tme",
        "rock.material",
        "holes[0].charge.explosive",
    }
    assert (
        got["bench.height"]["value"] == "12 mx"
        and "unknown unit 'mx'" in (got["bench.height"]["reason"])
    )
    assert "did you mean `end_time`?" in got["run.end_tme"]["reason"]
    assert "did you mean `mong_son_limestone`?" in got["rock.material"]["reason"]
    assert "did you mean `anfo`" in got["holes[0].charge.explosive"]["reason"]
    res = _check(tmp_path, text)  # for people: each on stderr, nothing on stdout
    assert res.exit_code == 2 and res.stdout == ""
    assert res.stderr.count("\nerror: ") == 4 and res.stderr.startswith("error: 4 problems")


def test_choice_and_preset_suggestions(tmp_path):
    res = _check(tmp_path, MINIMAL.replace('"equivalent_energy"', '"equivalent-energy"'), "--json")
    (e,) = json.loads(res.stdout)["errors"]
    assert (
        e["field"] == "bench.charge_scaling" and "did you mean `equivalent_energy`" in (e["reason"])
    )
    res = _check(tmp_path, MINIMAL, "--preset", "quik", "--json")
    assert res.exit_code == 2
    (e,) = json.loads(res.stdout)["errors"]
    assert e["field"] == "resolution.preset" and "did you mean `quick`" in e["reason"]


def test_unknown_material_in_materials_command():
    res = CliRunner().invoke(cli, ["materials", "ANFO", "--json"])
    assert res.exit_code == 2
    (e,) = json.loads(res.stdout)["errors"]
    assert "anfo" in e["reason"]


def test_core_commands_run_without_dask(tmp_path):
    """Dask is the optional `studies` extra: with it made unimportable, the run machinery
    imports, a design with unit strings checks, and `sweep` says how to install it."""
    p = tmp_path / "d.toml"
    p.write_text(MINIMAL.replace('"12 m"', '"1200 cm"'))
    code = (
        "import sys\n"
        "sys.modules['dask'] = sys.modules['distributed'] = None  # as if not installed\n"
        "import rockblast.blast, rockblast.study.sweep, rockblast.cli.main as m\n"
        "from click.testing import CliRunner\n"
        f"r = CliRunner().invoke(m.cli, ['check', {str(p)!r}, '--json'])\n"
        "assert r.exit_code == 0, r.output\n"
        "r = CliRunner().invoke(m.cli, ['sweep', sys.argv[1], '--delay', '0ms,1ms'])\n"
        "assert r.exit_code == 1 and 'rockblast[studies]' in r.output, r.output\n"
        "print(sorted(k for k, v in sys.modules.items() if v is not None\n"
        "             and k.split('.')[0] in ('dask', 'distributed')))\n"
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    out = subprocess.run(
        [sys.executable, "-c", code, str(p)], capture_output=True, text=True, env=env, cwd=tmp_path
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_rockblast_imports_dask_only_inside_functions():
    """No module of rockblast imports dask at its top level (pint may, when dask is there)."""
    for path in (ROOT / "src" / "rockblast").rglob("*.py"):
        tree = ast.parse(path.read_text())
        for node in tree.body:
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            assert not any(n.split(".")[0] in ("dask", "distributed") for n in names), path


@pytest.mark.parametrize(
    ("args", "field"),
    [
        (["sweep", "no_such.toml", "--delay", "1ms", "--json"], "DESIGN"),
        (["check", "--json"], "DESIGN"),
        (["check", str(ROOT / "examples" / "minimal.toml"), "--bogus", "--json"], "--bogus"),
        (["run", str(ROOT / "examples" / "minimal.toml"), "--threads", "x", "--json"], "--threads"),
    ],
)
def test_usage_errors_with_json_are_json(tmp_path, monkeypatch, args, field):
    """Errors click finds before the command runs (a missing file, an unknown option) are
    the one JSON object too, with exit status 2; without --json click's own message."""
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(cli, args)
    assert res.exit_code == 2
    (e,) = json.loads(res.stdout)["errors"]
    assert e["field"] == field and e["reason"]
    res = CliRunner().invoke(cli, [a for a in args if a != "--json"])
    assert res.exit_code == 2 and res.stdout == "" and "Error:" in res.stderr
    assert list(tmp_path.iterdir()) == []
