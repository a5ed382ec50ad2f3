"""``rockblast run``: one blast from a design file to a run folder."""

from __future__ import annotations

import logging
import sys
from pathlib import Path

import click

from rockblast.cli.common import emit, handle_errors, json_option
from rockblast.cli.runlog import current_verbosity, run_log, set_threads, threads_option
from rockblast.units import parse_quantity

log = logging.getLogger("rockblast.cli.run")


def _human(summary: dict) -> None:
    click.echo(
        f"{summary['case']} ({summary['preset']}): {summary['particles']:,} particles, "
        f"{summary['steps']:,} steps, {summary['wall_s']:.1f} s wall, "
        f"{summary['particle_updates_per_s'] / 1e6:.2f} M particle-updates/s"
    )
    if summary.get("face"):
        click.echo(
            f"{'cluster':<14}{'height m':>10}{'burden m':>10}{'v0 m/s':>10}{'response ms':>13}"
        )
        for r in summary["face"]:
            click.echo(
                f"{r['name']:<14}{r['height_m']:>10.2f}{r['burden_m']:>10.2f}"
                f"{r['velocity_m_s']:>10.2f}{r['response_time_ms']:>13.1f}"
            )
    fr = summary.get("flyrock", {})
    if fr:
        click.echo(
            f"flyrock: max distance {fr.get('max_distance_m', float('nan')):.1f} m, "
            f"max speed {fr.get('max_speed_m_s', float('nan')):.1f} m/s; "
            f"throw {summary.get('throw_m', float('nan')):.2f} m"
        )


@click.command("run")
@click.argument("design", type=click.Path(dir_okay=False))
@click.option("--quick", is_flag=True, help="Use the design's 'quick' resolution preset.")
@click.option("--preset", default=None, help="Resolution preset of the design.")
@click.option(
    "--output",
    "output",
    type=click.Path(file_okay=False),
    default=None,
    help="Run folder (default: runs/<design name>[-preset]).",
)
@click.option(
    "--loading",
    type=click.Choice(["explicit", "borehole_pressure"]),
    default=None,
    help="Explosive as particles (explicit) or a borehole-pressure boundary.",
)
@click.option("--end-time", default=None, help="Override the design's end time (e.g. '30 ms').")
@click.option("--resume", is_flag=True, help="Continue from the run folder's checkpoint.")
@click.option(
    "--overwrite", is_flag=True, help="Clear the run folder first if it holds a previous run."
)
@click.option("--no-progress", is_flag=True, help="No progress bar.")
@threads_option
@json_option
@handle_errors
def run_cmd(
    design,
    quick,
    preset,
    output,
    loading,
    end_time,
    resume,
    overwrite,
    no_progress,
    threads,
    as_json,
):
    """Run a blast DESIGN (TOML) and write results, plots and a report to a run folder.

    The folder is locked while the run writes it; a fresh run needs a new or empty folder,
    or --overwrite to clear a previous run's; --resume continues the folder's run."""
    from rockblast.blast import run_blast
    from rockblast.design import load_design
    from rockblast.io.runfolder import RunFolder, claim_run_folder, run_identity
    from rockblast.run import RunInterrupted

    if quick and preset not in (None, "quick"):
        raise click.UsageError("--quick and --preset name different presets")
    if resume and overwrite:
        raise click.UsageError("--resume continues the folder's run; --overwrite clears it")
    preset = "quick" if quick else preset
    d = load_design(design)
    if preset is not None:
        d.at_resolution(preset)  # validates the preset name before anything is written
    t_end = parse_quantity(end_time, "time", "--end-time") if end_time is not None else None
    n_threads = set_threads(threads)
    out = Path(output) if output else default_folder(d.name, preset)
    quiet = current_verbosity() < 0
    settings = {
        "design": str(Path(design).resolve()),
        "name": d.name,
        "preset": preset or "default",
        "loading": loading or "design",
        "end_time_s": t_end,
        "resume": resume,
        "threads": n_threads,
    }
    with claim_run_folder(
        out, run_identity(d, preset, loading), resume=resume, overwrite=overwrite
    ):
        if resume:
            _check_resumable(out, d, preset, t_end)
        try:
            with run_log(RunFolder(out), settings, echo_warnings=not quiet):
                log.info(
                    "running %s (preset %s) on %d thread(s) into %s",
                    d.name,
                    settings["preset"],
                    n_threads,
                    out,
                )
                summary = run_blast(
                    d,
                    preset=preset,
                    output=out,
                    loading=loading,
                    end_time=t_end,
                    resume=resume,
                    progress=not no_progress and not as_json and not quiet,
                )
        except RunInterrupted as exc:
            click.echo(
                f"interrupted at t = {exc.time:.6e} s (step {exc.step}); checkpoint "
                f"written to {exc.checkpoint}; continue with the same command and "
                "--resume",
                err=True,
            )
            sys.exit(130)
        except KeyboardInterrupt:  # a second Ctrl-C, or one before or after the time loop
            click.echo(
                "interrupted; the folder's checkpoint.h5 is the last good state: "
                "continue with the same command and --resume",
                err=True,
            )
            sys.exit(130)
    log.info("wrote %s (run.log: settings, versions, warnings)", out)
    summary["output_dir"] = str(out)
    emit(summary, as_json, _human)


def default_folder(name: str, preset: str | None) -> Path:
    """``runs/<name>[-<preset>]``; the design's name must be a plain file name, so that it
    can never point outside ``runs/`` (InputError naming ``name``)."""
    from rockblast.io.runfolder import safe_name

    safe_name(name, "name")
    if preset is not None:
        safe_name(preset, "--preset")
    return Path("runs") / (name + (f"-{preset}" if preset else ""))


def _check_resumable(folder: Path, design, preset, end_time) -> None:
    """Before the case is built: the folder has a readable checkpoint (CheckpointError
    naming the file otherwise) and the end time is not before it."""
    from rockblast.blast import sph_end_time
    from rockblast.errors import InputError
    from rockblast.run.checkpoint import CHECKPOINT, checkpoint_info, read_checkpoint

    ckpt = folder / CHECKPOINT
    if not ckpt.is_file():
        raise InputError("--resume", str(folder), f"no {CHECKPOINT} in the run folder")
    read_checkpoint(ckpt)  # the whole file: a truncated dataset shows only when read
    t_ckpt = checkpoint_info(ckpt)["time_s"]
    t_sph = sph_end_time(design, preset, end_time)
    if t_sph < t_ckpt:
        field = "--end-time" if end_time is not None else "run.end_time"
        raise InputError(
            field,
            t_sph,
            f"is before the checkpoint's time {t_ckpt!r} s: a "
            "resumed run goes on from the checkpoint, so nothing would run",
        )


def register(group: click.Group) -> None:
    group.add_command(run_cmd)
