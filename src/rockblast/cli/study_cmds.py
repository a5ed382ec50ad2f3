"""``rockblast sweep`` and ``rockblast calibrate``: studies over many blasts.

Every variant design is validated before the first task starts; bad input exits with
status 2 and writes nothing.
"""

from __future__ import annotations

from pathlib import Path

import click

from rockblast.cli.common import emit, handle_errors, json_option, output_option
from rockblast.cli.runlog import set_threads, threads_option
from rockblast.errors import InputError


def _token(text: str):
    """A command-line value: int, float, or the text itself (units, names)."""
    text = text.strip()
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return text


def _values(text: str, where: str) -> list:
    vals = [_token(v) for v in text.split(",") if v.strip()]
    if not vals:
        raise InputError(where, text, "give comma-separated values")
    return vals


def _sweep_target(delays, params):
    if bool(delays) + len(params) != 1:
        raise InputError(
            "--delay/--param",
            [delays, *params],
            "sweep exactly one parameter: --delay V1,V2,... or one --param PATH=V1,V2,...",
        )
    if delays:
        return "delay", _values(delays, "--delay")
    path, eq, vals = params[0].partition("=")
    if not eq or not path.strip():
        raise InputError(
            "--param", params[0], "use PATH=V1,V2,... e.g. holes[0].stemming.length=2m,2.5m,3m"
        )
    return path.strip(), _values(vals, "--param")


def _human_sweep(r: dict) -> None:
    info = r["sweep"]
    click.echo(
        f"Sweep of {info['parameter']} over {info['variants']} variants "
        f"({info['failed']} failed) in {info['wall_s']:.1f} s"
    )
    click.echo(
        f"{'value':>14} {'throw m':>9} {'flyrock m':>10} {'speed m/s':>10} "
        f"{'slope deg':>10} {'range m':>8} {'v face m/s':>11}  status"
    )
    f = lambda x: "-" if x is None else f"{x:.2f}"
    for row in r["rows"]:
        click.echo(
            f"{row['value_text']:>14} {f(row['throw_m']):>9} "
            f"{f(row['flyrock_max_distance_m']):>10} {f(row['flyrock_max_speed_m_s']):>10} "
            f"{f(row['pile_slope_deg']):>10} {f(row['pile_range_m']):>8} "
            f"{f(row['face_velocity_mean_m_s']):>11}  {row['status']}"
        )


@click.command("sweep")
@click.argument("design", type=click.Path(exists=True, dir_okay=False))
@click.option(
    "--delay",
    "delays",
    default=None,
    help="Inter-row delays to sweep, e.g. 25ms,50ms,75ms (row k fires at k × delay).",
)
@click.option(
    "--param",
    "params",
    multiple=True,
    help="Design parameter and values, PATH=V1,V2,... (e.g. bench.height=10m,12m).",
)
@click.option("--preset", default=None, help="Resolution preset of the design (e.g. quick).")
@output_option
@click.option("--scheduler", default=None, help="Address of an existing Dask scheduler.")
@click.option(
    "--workers",
    type=int,
    default=None,
    help="Workers of the local Dask cluster (default: cores, at most one per variant).",
)
@json_option
@handle_errors
def sweep_cmd(design, delays, params, preset, output, scheduler, workers, as_json):
    """Run DESIGN once per value of one parameter, as Dask tasks; write one run folder per
    variant, sweep.json and sweep.png."""
    from rockblast.study.sweep import sweep, sweep_specs

    parameter, values = _sweep_target(delays, params)
    if workers is not None and workers < 1:
        raise InputError("--workers", workers, "must be at least 1")
    out = Path(output or f"sweep_{Path(design).stem}_{parameter.split('[')[0]}")
    sweep_specs(design, parameter, values, preset=preset, output=out)  # fail before Dask
    _require_dask()
    result = sweep(
        design,
        parameter,
        values,
        preset=preset,
        output=out,
        scheduler=scheduler,
        n_workers=workers,
        runner=_runner(),
    )
    emit(result, as_json, _human_sweep)


def _runner():
    """What runs one blast: the click context's ``obj["runner"]`` when a caller (a test)
    gives one, else None (rockblast.blast.run_blast)."""
    obj = click.get_current_context().obj
    return obj.get("runner") if isinstance(obj, dict) else None


def _require_dask() -> None:
    """Dask is the optional ``studies`` extra: say how to get it instead of a traceback."""
    import importlib.util

    if importlib.util.find_spec("dask") is None or importlib.util.find_spec("distributed") is None:
        raise click.ClickException(
            "rockblast sweep runs its variants on Dask, which is not installed: "
            "pip install 'rockblast[studies]'"
        )


def _bounds(text: str):
    parts = text.rsplit(":", 2)
    if len(parts) != 3 or not parts[0].strip():
        raise InputError("--param", text, "use PATH:LOWER:UPPER, e.g. explosive_energy:0.8:1.2")
    return parts[0].strip(), _token(parts[1]), _token(parts[2])


def _human_calibration(r: dict) -> None:
    click.echo(r["note"])
    if not r.get("optimum_found", True):
        click.echo(r["reason"])
        return
    for p in r["parameters"]:
        click.echo(
            f"  {p['name']} = {p['fitted']:.5g}  (bounds {p['lower']:.4g} .. "
            f"{p['upper']:.4g}{', at a bound' if p['at_bound'] else ''})"
        )
    f = lambda x: "-" if x is None else f"{x:.1f} %"
    click.echo(
        f"remaining mean absolute error: velocity {f(r['velocity_mape_percent'])}, "
        f"response time {f(r['response_time_mape_percent'])}; {r['runs']} runs"
    )


@click.command("calibrate")
@click.argument("design", type=click.Path(exists=True, dir_okay=False))
@click.option(
    "--measurements",
    required=True,
    type=click.Path(exists=True, dir_okay=False),
    help="CSV with columns height_m, velocity_m_s, response_time_ms.",
)
@click.option(
    "--param",
    "params",
    multiple=True,
    required=True,
    help="Parameter to fit with its bounds, PATH:LOWER:UPPER (repeat for more).",
)
@click.option("--preset", default=None, help="Resolution preset of the design (e.g. quick).")
@output_option
@click.option(
    "--max-runs", type=int, default=30, show_default=True, help="Largest number of blasts to run."
)
@threads_option
@json_option
@handle_errors
def calibrate_cmd(design, measurements, params, preset, output, max_runs, threads, as_json):
    """Fit parameters of DESIGN to measured face velocities and response times
    (a calibration: the fitted values hold for this case, they are not a prediction)."""
    from rockblast.study.calibrate import calibrate

    parameters = [_bounds(p) for p in params]
    set_threads(threads)  # the blasts run in this process, one after another
    out = Path(output or f"calibration_{Path(design).stem}")
    result = calibrate(
        design,
        measurements,
        parameters,
        preset=preset,
        output=out,
        max_runs=max_runs,
        runner=_runner(),
    )
    emit(result, as_json, _human_calibration)


def register(group: click.Group) -> None:
    group.add_command(sweep_cmd)
    group.add_command(calibrate_cmd)
