"""Shared test helpers: writing a stand-in run's summary, the study commands' group
(the studies take the function that runs one blast as ``runner``; the CLI takes it from
click's context object, ``obj={"runner": ...}``), the DEM tests' bonded rock, and the small
3D block design of the 3D tests."""

from __future__ import annotations

import json
from pathlib import Path

import click
import pytest

from rockblast.cli import study_cmds
from rockblast.materials.library import get_material


def sandstone_micro(**over) -> dict:
    """sandstone_bonded's micro-parameters from the library (Cui et al. 2023's hard rock)
    as keyword arguments of rockblast.dem.bonded.BondParams, with ``over`` replaced."""
    from rockblast.dem.bonded import BondParams

    b = get_material("sandstone_bonded").bonded
    return {k: float(getattr(b, k)) for k in BondParams.FIELDS} | over


def write_summary(output, summary: dict) -> dict:
    """What a run does last: the run folder with its summary.json."""
    out = Path(output)
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(summary))
    return summary


@pytest.fixture
def cli_group():
    """A click group holding only the study commands (sweep, calibrate)."""

    @click.group()
    def group():
        pass

    study_cmds.register(group)
    return group


BAR = (0.12, 0.016, 1.0e-3, 1.66e-3, 2600.0)  # W, H, r_min, r_max, ρ: a bar 45 × 6 discs


def packed_bar():
    """The packed sandstone_bonded bar (:data:`BAR`), freed from its box and brought to
    rest with local damping (3000 steps, no bond broken): (x, r, bonds, dt, ρ_bulk)."""
    import numpy as np

    from rockblast.dem import discs
    from rockblast.dem.bonded import BondedDEMSystem, BondParams, Bonds
    from rockblast.dem.specimen import pack

    w, h, r_min, r_max, rho = BAR
    p = BondParams(**sandstone_micro())
    sp = pack(w, h, r_min, r_max, 0.16, rho, p, seed=1, sigma0=1e6)
    st = discs(sp.state.x.copy(), sp.state.r, rho)
    b = sp.bonds
    bonds = Bonds(b.pair.copy(), b.force.copy(), b.geo.copy(), b.strength.copy())
    system = BondedDEMSystem(st, p, bonds=bonds, gravity=(0.0, 0.0))
    dt = system.stable_dt()
    system.advance(3000, dt)
    assert not system.breaks["i"]
    return st.x.copy(), st.r.copy(), system.bonds, dt, float(np.sum(st.mass)) / (w * h)


def key_paths(obj, prefix="", rename=None):
    """Dotted key paths of a summary: rows of a list of dicts as ``key[].field``;
    ``rename(prefix, key)`` names a key as the docs list it (e.g. keys that are the
    case's material names as ``NAME``)."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            k = rename(prefix, k) if rename else k
            yield prefix + k
            yield from key_paths(v, prefix + k + ".", rename)
    elif isinstance(obj, list) and obj and isinstance(obj[0], dict):
        for row in obj:
            for k, v in row.items():
                yield f"{prefix[:-1]}[].{k}"
                yield from key_paths(v, f"{prefix[:-1]}[].{k}.", rename)


def block_3d(z="0.6 m", width="1.2 m", floor_in_front="0.5 m", **over) -> dict:
    """A 2 m vertical-faced 3D block of El Aljibe rock, ``width`` along z, with one 100 mm
    emulsion hole 1 m behind the face at collar z = ``z`` (a design dict; ``over``
    replaces top-level sections, ``bench_extra`` adds bench keys)."""
    bench = {
        "height": "2 m",
        "face_angle": "90 deg",
        "floor_in_front": floor_in_front,
        "rock_behind": "2 m",
        "rock_below": "0.6 m",
        "width": width,
        **over.pop("bench_extra", {}),
    }
    return {
        "name": "block",
        "dimension": 3,
        "bench": bench,
        "rock": {"material": "el_aljibe_rock"},
        "holes": [
            {
                "collar": ["-1.0 m", "2 m", z],
                "diameter": "100 mm",
                "length": "2.2 m",
                "charge": {"explosive": "el_aljibe_emulsion", "length": "1.4 m"},
                "stemming": {"material": "el_aljibe_stemming", "length": "0.8 m"},
            }
        ],
        "resolution": {"spacing": "100 mm"},
        "run": {"end_time": "5 ms", "output_interval": "1 ms"},
        **over,
    }
