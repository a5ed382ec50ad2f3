"""``rockblast examples``: list the example designs that ship with rockblast, copy one out.

The designs are package data (``rockblast/examples/*.toml``), so a wheel install has them
too; the repository's ``examples/`` holds the same files (tests/test_examples_packaged.py).
"""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

import click

from rockblast.cli.common import emit, handle_errors, json_option
from rockblast.errors import InputError, did_you_mean


def example_files() -> dict[str, resources.abc.Traversable]:
    """Example name -> its packaged TOML file, sorted by name."""
    folder = resources.files("rockblast").joinpath("examples")
    found = [f for f in folder.iterdir() if f.name.endswith(".toml")]
    return {f.name.removesuffix(".toml"): f for f in sorted(found, key=lambda f: f.name)}


def _describe(name: str, f) -> dict:
    data = tomllib.loads(f.read_text(encoding="utf-8"))
    holes = data.get("holes") or []
    return {
        "name": name,
        "description": data.get("description", ""),
        "dimension": data.get("dimension", 2),
        "holes": len(holes) if holes else None,
        "file": f"{name}.toml",
    }


def _human_list(r: dict) -> None:
    width = max(len(e["name"]) for e in r["examples"]) + 2
    for e in r["examples"]:
        click.echo(f"{e['name']:<{width}}{e['description']}")
    click.echo("\ncopy one with: rockblast examples copy NAME [DEST]")


@click.group("examples", invoke_without_command=True)
@json_option
@click.pass_context
@handle_errors
def examples_group(ctx: click.Context, as_json: bool) -> None:
    """List the example blast designs (copy one with `rockblast examples copy NAME`)."""
    if ctx.invoked_subcommand is None:
        files = example_files()
        emit({"examples": [_describe(n, f) for n, f in files.items()]}, as_json, _human_list)


@examples_group.command("copy")
@click.argument("name")
@click.argument("dest", required=False, type=click.Path())
@click.option("--force", is_flag=True, help="Replace DEST if it exists.")
@json_option
@handle_errors
def copy_cmd(name: str, dest: str | None, force: bool, as_json: bool) -> None:
    """Copy example NAME to DEST (a file, or a folder to put NAME.toml in; default
    ./NAME.toml)."""
    files = example_files()
    key = name.removesuffix(".toml")
    if key not in files:
        raise InputError(
            "NAME", name, f"no such example (see `rockblast examples`){did_you_mean(key, files)}"
        )
    target = Path(dest) if dest else Path(f"{key}.toml")
    if target.is_dir():
        target = target / f"{key}.toml"
    if target.exists() and not force:
        raise InputError("DEST", str(target), "exists; give another name or --force")
    if not target.parent.is_dir():
        raise InputError("DEST", str(target), "its folder does not exist")
    target.write_bytes(files[key].read_bytes())
    result = {"example": key, "copied_to": str(target)}
    emit(result, as_json, lambda r: click.echo(f"wrote {r['copied_to']}"))


def register(group: click.Group) -> None:
    group.add_command(examples_group)
