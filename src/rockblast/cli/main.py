"""``rockblast`` command group. Each command family lives in its own module."""

from __future__ import annotations

import importlib

import click

from rockblast import __version__

# Modules that add commands to the group; each defines ``register(group)``.
COMMAND_MODULES = [
    "rockblast.cli.design_cmds",
    "rockblast.cli.materials_cmds",
    "rockblast.cli.ballistics_cmds",
    "rockblast.cli.material_test_cmds",
    "rockblast.cli.run_cmds",
    "rockblast.cli.study_cmds",
    "rockblast.cli.export_cmds",
]


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="rockblast")
def cli() -> None:
    """rockblast: simulate rock blasting from a blast design."""


def _register_all() -> None:
    for name in COMMAND_MODULES:
        try:
            mod = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:  # a family not written yet
                continue
            raise
        mod.register(cli)


_register_all()


def main() -> None:
    cli()


if __name__ == "__main__":  # pragma: no cover
    main()
