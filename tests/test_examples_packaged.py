"""The example designs ship with the package (rockblast/examples/*.toml, found through
importlib.resources as in a wheel install), equal to the repository's examples/, and
`rockblast examples` lists and copies them."""

from __future__ import annotations

import glob
import json
import tomllib
from importlib import resources
from pathlib import Path

import pytest
from click.testing import CliRunner

from rockblast.cli.main import cli
from rockblast.design import load_design

ROOT = Path(__file__).resolve().parents[1]
REPO = {p.stem: p for p in sorted((ROOT / "examples").glob("*.toml"))}


def _packaged() -> dict:
    folder = resources.files("rockblast").joinpath("examples")
    return {f.name.removesuffix(".toml"): f for f in folder.iterdir() if f.name.endswith(".toml")}


def test_packaged_examples_equal_the_repository_ones():
    packaged = _packaged()
    fix = "copy examples/*.toml to src/rockblast/examples/ (the packaged copies)"
    assert set(packaged) == set(REPO) and "minimal" in packaged, fix
    for name, path in REPO.items():  # a copy, not a link: the same bytes
        assert packaged[name].read_bytes() == path.read_bytes(), f"{name}: {fix}"
        assert not path.is_symlink()


def test_package_data_patterns_match_files():
    """Every package-data glob of pyproject.toml matches files (``examples/*.toml`` matched
    nothing while the examples lived only at the repository root)."""
    conf = tomllib.loads((ROOT / "pyproject.toml").read_text())
    patterns = conf["tool"]["setuptools"]["package-data"]["rockblast"]
    for pattern in patterns:
        assert glob.glob(str(ROOT / "src" / "rockblast" / pattern)), pattern


def test_cli_lists_the_examples():
    res = CliRunner().invoke(cli, ["examples", "--json"])
    assert res.exit_code == 0, res.output
    listed = {e["name"]: e for e in json.loads(res.stdout)["examples"]}
    assert set(listed) == set(REPO)
    for name, e in listed.items():
        assert e["description"] == tomllib.loads(REPO[name].read_text())["description"]


def test_cli_copies_an_example(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = CliRunner().invoke(cli, ["examples", "copy", "minimal"])
    assert res.exit_code == 0, res.output
    assert (tmp_path / "minimal.toml").read_bytes() == REPO["minimal"].read_bytes()
    assert load_design(tmp_path / "minimal.toml").name == "minimal"
    (tmp_path / "d").mkdir()
    res = CliRunner().invoke(cli, ["examples", "copy", "mong_son", "d"])
    assert res.exit_code == 0 and (tmp_path / "d" / "mong_son.toml").is_file()


@pytest.mark.parametrize(
    ("args", "field", "said"),
    [
        (["minimal"], "DEST", "exists"),  # after a first copy: not overwritten
        (["Minimal", "x.toml"], "NAME", "did you mean `minimal`"),
        (["minimal", "no/such/x.toml"], "DEST", "folder does not exist"),
    ],
)
def test_cli_copy_refusals(tmp_path, monkeypatch, args, field, said):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "minimal.toml").write_text("mine")
    res = CliRunner().invoke(cli, ["examples", "copy", *args, "--json"])
    assert res.exit_code == 2
    (e,) = json.loads(res.stdout)["errors"]
    assert e["field"] == field and said in e["reason"]
    assert (tmp_path / "minimal.toml").read_text() == "mine"
