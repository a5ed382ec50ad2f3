"""docs/output.md documents everything a run writes: every file of a quick run's folder,
every key of its summary.json, every snapshot field (with the unit the files carry), every
energy column and flight dataset. A key added to the code and not to the docs fails here."""

from __future__ import annotations

import re
from pathlib import Path

import h5py
import pytest

from conftest import key_paths
from rockblast.blast import run_blast
from rockblast.design import design_from_dict, load_design
from rockblast.io.csv import read_history_csv
from rockblast.io.fields import SNAPSHOT_FIELDS

ROOT = Path(__file__).resolve().parents[1]
DOC = (ROOT / "docs" / "output.md").read_text()
MONG_SON = ROOT / "examples" / "mong_son.toml"


def _section(title: str) -> str:
    start = DOC.index(f"## {title}")
    nxt = DOC.find("\n## ", start + 3)
    return DOC[start : nxt if nxt >= 0 else len(DOC)]


def _ticked(text: str) -> set[str]:
    return set(re.findall(r"`([^`\n]+)`", text))


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    """Mong Son, quick preset, a face cluster added, 20 ms of SPH (~40 s on one core)."""
    out = tmp_path_factory.mktemp("ms")
    raw = load_design(MONG_SON).to_dict()
    raw["monitors"] = [{"kind": "cluster", "name": "mid", "face_height": "4 m", "radius": "0.3 m"}]
    design = design_from_dict(raw, base_dir=MONG_SON.parent)
    summary = run_blast(design, preset="quick", output=out, handoff_time=0.02)
    return summary, out


def _paths(obj):
    """Summary key paths; the material counts (keyed by the case's material names) as
    ``materials.NAME``."""
    return key_paths(obj, rename=lambda prefix, k: "NAME" if prefix == "materials." else k)


def test_every_summary_key_is_documented(quick):
    summary, _ = quick
    keys = set(_paths(summary))
    assert {"face[].plateau_found", "energy.error_J", "flyrock.farthest[].mass_kg"} <= keys
    missing = sorted(keys - _ticked(_section("`summary.json`")))
    assert not missing, f"summary.json keys not in docs/output.md: {missing}"


def test_every_file_of_the_run_folder_is_listed(quick):
    _, out = quick
    listing = _section("Run folder").split("```")[1]
    names = {line.split()[0] for line in listing.splitlines()[1:] if line.strip()}
    for path in out.iterdir():
        name = path.name + ("/NAME.csv" if path.is_dir() else "")
        assert name in names, f"{name} is not in the run-folder listing"
    assert (out / "energy.png").is_file() and (out / "blast.gif").is_file()


def test_every_snapshot_field_is_documented_with_its_unit(quick):
    _, out = quick
    table = {}
    for line in _section("`snapshots.h5`").splitlines():
        m = re.match(r"\| `([^`]+)` \| ([^|]+) \|", line)
        if m:
            table[m.group(1)] = [u.strip() for u in m.group(2).split(" / ")]
    with h5py.File(out / "snapshots.h5") as f:
        g = f["snapshots"][sorted(f["snapshots"])[-1]]
        assert set(g) == set(table) == set(SNAPSHOT_FIELDS)
        for name, ds in g.items():
            units = table[name]
            assert ds.attrs["units"] == units[-1], name  # a 2D run: the 2D unit (last)
            assert SNAPSHOT_FIELDS[name][0] == units[0], name


def test_every_energy_column_and_flight_dataset_is_documented(quick):
    _, out = quick
    cols, _ = read_history_csv(out / "energy.csv")
    assert not set(cols) - _ticked(_section("Energy balance"))
    with h5py.File(out / "flight.h5") as f:
        assert not set(f) - _ticked(_section("`flight.h5`"))
        assert all("units" in ds.attrs for ds in f.values())
