"""Verbosity (-v/-q), the Numba thread count (--threads) and the run log of a run folder.

``run.log`` holds, one time-stamped line each: the command line, the settings, the versions
(python, numpy, numba, rockblast, ...), the thread count, every warning and log message of
the run, and how it ended (wall time, or the error).
"""

from __future__ import annotations

import contextlib
import logging
import sys
import time
import warnings

import click

from rockblast.errors import InputError

LOGGER = "rockblast"
# verbosity (-q: -1, default 0, -v: 1, -vv: 2) -> level of the messages shown on stderr
LEVELS = {-1: logging.ERROR, 0: logging.WARNING, 1: logging.INFO, 2: logging.DEBUG}

threads_option = click.option(
    "--threads",
    type=int,
    default=None,
    help="Numba threads for the run (default: NUMBA_NUM_THREADS, else all cores).",
)


class _Stderr(logging.Handler):
    """Messages to whatever stderr is now (click's test runner swaps it per call)."""

    def emit(self, record: logging.LogRecord) -> None:
        click.echo(f"{record.levelname.lower()}: {record.getMessage()}", err=True)


@contextlib.contextmanager
def verbosity(level: int):
    """Show the ``rockblast`` logger's messages at ``level`` and above on stderr."""
    logger = logging.getLogger(LOGGER)
    handler = _Stderr(LEVELS[max(-1, min(2, level))])
    old = logger.level
    logger.addHandler(handler)
    logger.setLevel(min(handler.level, logging.INFO))  # INFO reaches the run log too
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.setLevel(old)


def current_verbosity() -> int:
    ctx = click.get_current_context(silent=True)
    obj = ctx.find_root().obj if ctx is not None else None
    return int((obj or {}).get("verbosity", 0))


def set_threads(n: int | None) -> int:
    """Numba's thread count for this process (``n`` None: leave it); InputError naming
    ``--threads`` outside 1..NUMBA_NUM_THREADS (the pool's size, fixed when Numba starts)."""
    import numba

    top = int(numba.config.NUMBA_NUM_THREADS)
    if n is not None:
        if not 1 <= n <= top:
            raise InputError(
                "--threads",
                n,
                f"must be between 1 and {top} (Numba's pool: NUMBA_NUM_THREADS or the cores)",
            )
        numba.set_num_threads(n)
    return int(numba.get_num_threads())


class _ToLog(logging.Handler):
    def __init__(self, folder):
        super().__init__(logging.INFO)
        self.folder = folder

    def emit(self, record: logging.LogRecord) -> None:
        self.folder.log(f"{record.levelname.lower()}: {record.name}: {record.getMessage()}")


def _log_only(path) -> bool:
    from rockblast.io.runfolder import LOCK, MARKER

    return sorted(p.name for p in path.iterdir() if p.name not in (LOCK, MARKER)) == ["run.log"]


@contextlib.contextmanager
def run_log(folder, settings: dict, *, echo_warnings: bool = True):
    """Write ``run.log`` in ``folder`` (a :class:`rockblast.io.runfolder.RunFolder`) for
    the ``with`` block: settings and versions first, then every warning and log message,
    then the outcome. Warnings still reach stderr unless ``echo_warnings`` is False."""
    import numba

    from rockblast.io.runfolder import versions

    folder.log("start: " + " ".join(sys.argv))
    for key, value in settings.items():
        folder.log(f"setting: {key} = {value!r}")
    for pkg, v in versions().items():
        folder.log(f"version: {pkg} {v}")
    folder.log(f"threads: {numba.get_num_threads()} (pool {numba.config.NUMBA_NUM_THREADS})")
    logger = logging.getLogger(LOGGER)
    handler = _ToLog(folder)
    logger.addHandler(handler)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        shown = warnings.showwarning

        def show(message, category, filename, lineno, file=None, line=None):
            folder.log(f"warning: {category.__name__}: {message} ({filename}:{lineno})")
            if echo_warnings:
                shown(message, category, filename, lineno, file, line)

        warnings.showwarning = show
        try:
            yield
        except BaseException as exc:
            if _log_only(folder.path):  # failed before writing anything: leave nothing
                (folder.path / "run.log").unlink()
            else:
                wall = time.perf_counter() - t0
                folder.log(f"failed after {wall:.1f} s: {type(exc).__name__}: {exc}")
            raise
        else:
            folder.log(f"finished: {time.perf_counter() - t0:.1f} s wall")
        finally:
            logger.removeHandler(handler)
