"""``rockblast materials``: list the library, show one material, import LS-DYNA cards.

``rockblast materials`` lists, ``rockblast materials NAME`` shows one (these are the
``list`` and ``show`` subcommands written short), ``rockblast materials import CARDS.k
--units g-cm-us`` converts LS-DYNA keyword cards into a library file.
"""

from __future__ import annotations

import click

from rockblast.cli.common import emit, handle_errors, json_option
from rockblast.io.runfolder import dumps

library_option = click.option(
    "--library",
    "library",
    multiple=True,
    type=click.Path(dir_okay=False),
    help="Extra library file (TOML, same format); repeatable; later files override.",
)
_VALUE_OPTIONS = {"--library"}


class _MaterialsGroup(click.Group):
    """A group whose bare form lists and whose ``NAME`` form shows one material."""

    def parse_args(self, ctx, args):
        if args and args[0] in ("-h", "--help"):
            return super().parse_args(ctx, args)
        if not args or args[0] not in self.commands:
            positional, skip = [], False
            for a in args:
                if skip:
                    skip = False
                elif a in _VALUE_OPTIONS:
                    skip = True
                elif not a.startswith("-"):
                    positional.append(a)
            args = ["show" if positional else "list", *args]
        return super().parse_args(ctx, args)


@click.group("materials", cls=_MaterialsGroup)
def materials_group() -> None:
    """The material library: `rockblast materials [NAME] [--json] [--library FILE]`."""


@materials_group.command("list")
@json_option
@library_option
@handle_errors
def list_cmd(as_json: bool, library) -> None:
    """List the library's materials with their kind and source."""
    from rockblast.materials.library import load_library

    lib = load_library(tuple(library))
    names = lib.names()
    result = {
        "materials": names,
        "kinds": {n: lib.kind(n) for n in names},
        "sources": {n: str(lib.entry(n).get("source", "")) for n in names},
    }

    def human(r):
        width = max(len(n) for n in names)
        for n in names:
            src = r["sources"][n]
            src = src if len(src) <= 70 else src[:67] + "..."
            click.echo(f"{n:<{width}}  {r['kinds'][n]:<9}  {src}")

    emit(result, as_json, human)


@materials_group.command("show")
@click.argument("name")
@json_option
@library_option
@handle_errors
def show_cmd(name: str, as_json: bool, library) -> None:
    """Show one material with its parameters and units."""
    from rockblast.materials.export import material_rows, material_to_dict
    from rockblast.materials.library import load_library

    lib = load_library(tuple(library))
    mat = lib.get(name)
    result = material_to_dict(mat)

    def human(r):
        click.echo(f"{mat.name}  ({mat.kind})")
        click.echo(f"source: {mat.source}")
        for label, value, unit in material_rows(mat):
            click.echo(f"  {label:<22} {value:>14} {unit}")
        if "cj" in r:
            click.echo(f"CJ check: {r['cj']['message']}")
        if mat.notes:
            click.echo(f"notes: {mat.notes}")

    emit(result, as_json, human)


@materials_group.command("import")
@click.argument("cards", type=click.Path(exists=True, dir_okay=False))
@click.option(
    "--units",
    required=True,
    help="Unit system of the cards: kg-m-s, g-cm-us, ton-mm-s, g-mm-ms, kg-mm-ms.",
)
@click.option(
    "--output",
    "output",
    type=click.Path(dir_okay=False),
    default=None,
    help="Library file (TOML) to write; without it the TOML goes to stdout.",
)
@json_option
@handle_errors
def import_cmd(cards: str, units: str, output: str | None, as_json: bool) -> None:
    """Convert LS-DYNA keyword cards (*MAT_..., *EOS_JWL, *PART) into library entries."""
    from rockblast.materials.export import (
        dumps_library,
        material_to_dict,
        material_to_table,
        write_library_toml,
    )
    from rockblast.materials.lsdyna import import_cards, skipped_message

    mats, skipped = import_cards(cards, units)
    header = f"Imported by rockblast from {cards} (units {units}); values in SI."
    if skipped:  # said on stderr, in the JSON and in the file: nothing is dropped silently
        header += "\n" + skipped_message(skipped)
        click.echo(f"warning: {skipped_message(skipped)}", err=True)
    if output:
        write_library_toml(mats, output, header)
    result = {
        "materials": [material_to_dict(m) for m in mats],
        "units": units,
        "output": output,
        "skipped": skipped,
    }
    if as_json:
        click.echo(dumps(result))
    elif output:
        click.echo(f"wrote {len(mats)} material(s) to {output}: " + ", ".join(m.name for m in mats))
    else:
        click.echo(dumps_library({m.name: material_to_table(m) for m in mats}, header), nl=False)


def register(group: click.Group) -> None:
    group.add_command(materials_group)
