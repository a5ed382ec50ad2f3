"""Helpers shared by every command: ``--json`` output, error handling, exit codes."""

from __future__ import annotations

import functools
import sys

import click

from rockblast.errors import InputError, InputErrors, InstabilityError
from rockblast.io.runfolder import dumps

EXIT_INPUT = 2
EXIT_UNSTABLE = 3

json_option = click.option(
    "--json", "as_json", is_flag=True, help="Print exactly one JSON object on stdout."
)
output_option = click.option(
    "--output",
    "output",
    type=click.Path(file_okay=False),
    default=None,
    help="Run folder for results (manifest, HDF5, plots, summary.json).",
)


def emit(result: dict, as_json: bool, human=None) -> None:
    """Print ``result`` as one JSON object, or through ``human(result)`` for people."""
    if as_json:
        click.echo(dumps(result))
    elif human is not None:
        human(result)
    else:
        for k, v in result.items():
            click.echo(f"{k}: {v}")


def error_object(errors: list[InputError], kind: str = "input") -> dict:
    """The one JSON object of a failed command: ``error`` sums it up (kind, exit status,
    message, count), ``errors`` lists each field, value and reason."""
    items = [e.as_dict() for e in errors]
    message = (
        str(errors[0])
        if len(errors) == 1
        else f"{len(errors)} errors: " + "; ".join(str(e) for e in errors)
    )
    status = EXIT_UNSTABLE if kind == "unstable" else EXIT_INPUT
    return {
        "error": {"kind": kind, "exit_status": status, "message": message, "count": len(items)},
        "errors": items,
    }


def _fail(errors: list, as_json: bool, kind: str = "input") -> None:
    if as_json:
        click.echo(dumps(error_object(errors, kind)))
    else:
        if len(errors) > 1:
            click.echo(f"error: {len(errors)} problems, each below", err=True)
        for e in errors:
            click.echo(f"error: {e}", err=True)
    sys.exit(EXIT_UNSTABLE if kind == "unstable" else EXIT_INPUT)


def handle_errors(fn):
    """Turn input errors into a clear message and exit status 2 (no traceback): on stderr,
    or with ``--json`` as one JSON object on stdout (:func:`error_object`)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        as_json = bool(kwargs.get("as_json"))
        try:
            return fn(*args, **kwargs)
        except InputErrors as exc:
            _fail(exc.errors, as_json)
        except InputError as exc:
            _fail([exc], as_json)
        except InstabilityError as exc:
            if as_json:
                obj = error_object([InputError("run", exc.time, exc.reason)], "unstable")
                obj["error"]["message"] = str(exc)
                obj["error"].update(time_s=exc.time, step=exc.step, particles=exc.particles[:100])
                click.echo(dumps(obj))
            else:
                click.echo(f"error: {exc}", err=True)
            sys.exit(EXIT_UNSTABLE)
        except click.UsageError as exc:
            if not as_json:
                raise
            click.echo(dumps(error_object([InputError("usage", None, exc.format_message())])))
            sys.exit(EXIT_INPUT)

    return wrapper
