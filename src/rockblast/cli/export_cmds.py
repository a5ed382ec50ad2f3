"""``rockblast export RUN --format vtu|vtkhdf|csv``: a run's snapshots as files for other
tools (ParaView, VisIt, spreadsheets), one per snapshot (rockblast.io.export)."""

from __future__ import annotations

import click

from rockblast.cli.common import emit, handle_errors, json_option


@click.command("export")
@click.argument("run_folder", metavar="RUN", type=click.Path(file_okay=False))
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["vtu", "vtkhdf", "csv"]),
    default="vtu",
    show_default=True,
    help="vtu (VTK XML + a .pvd time series), vtkhdf (VTK's HDF5 format) or csv.",
)
@click.option(
    "--out",
    type=click.Path(file_okay=False),
    default=None,
    help="Folder for the files (default: RUN/export-FORMAT).",
)
@json_option
@handle_errors
def export_cmd(run_folder, fmt, out, as_json):
    """Write every snapshot of the run folder RUN as a VTU, VTKHDF or CSV file."""
    from rockblast.io.export import export_run

    files = export_run(run_folder, fmt, out)
    result = {"format": fmt, "files": [str(f) for f in files], "count": len(files)}
    emit(
        result,
        as_json,
        lambda r: click.echo(f"{r['count']} {fmt} files in {files[0].parent}"),
    )


def register(group) -> None:
    group.add_command(export_cmd)
