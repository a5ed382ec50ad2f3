"""Shared test helpers: writing a stand-in run's summary, and the study commands' group
(the studies take the function that runs one blast as ``runner``; the CLI takes it from
click's context object, ``obj={"runner": ...}``)."""

from __future__ import annotations

import json
from pathlib import Path

import click
import pytest

from rockblast.cli import study_cmds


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
