"""Shared test helpers: writing a stand-in run's summary, the study commands' group
(the studies take the function that runs one blast as ``runner``; the CLI takes it from
click's context object, ``obj={"runner": ...}``), and the DEM tests' bonded rock."""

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
    b = get_material("sandstone_bonded").bonded
    names = ("effective_modulus", "stiffness_ratio", "friction", "bond_modulus",
             "bond_stiffness_ratio", "tensile_strength", "cohesion", "friction_angle")  # fmt: skip
    return {k: float(getattr(b, k)) for k in names} | over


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
