"""The run-folder convention shared by every command that writes results.

A run folder holds ``manifest.json`` (inputs, versions, timings), HDF5 data,
PNG plots and ``summary.json`` (headline results, keys with units in their names).
Nothing is created until a command has validated its input, so a bad input never
leaves a half-written folder behind.

One run writes a folder at a time: :func:`folder_lock` holds an exclusive ``flock`` on
``.rockblast.lock`` inside it while a run writes (the kernel drops it when the process
dies, even by SIGKILL, so a lock is never stale). :func:`claim_run_folder` is what
``rockblast run`` does before any work: the folder must be creatable and writable, free,
and empty or (with ``overwrite``) a previous run's, which is then cleared; it leaves a
``.rockblast-run.json`` naming the case, which a resume must match.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import platform
import re
import shutil
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rockblast.errors import InputError

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: folders are not locked
    fcntl = None

LOCK = ".rockblast.lock"
MARKER = ".rockblast-run.json"
# Files that only a rockblast run writes: a folder holding one of them is a run folder.
RUN_FILES = (MARKER, "manifest.json", "summary.json", "checkpoint.h5", "snapshots.h5")
SAFE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,99}")


def _jsonable(obj):
    """Turn NumPy scalars/arrays and paths into plain JSON types."""
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    return obj


def dumps(obj) -> str:
    return json.dumps(_jsonable(obj), indent=2, sort_keys=False)


def versions() -> dict[str, str]:
    import importlib.metadata as md

    out = {"python": sys.version.split()[0], "platform": platform.platform()}
    for pkg in ("rockblast", "numpy", "numba", "scipy", "h5py"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:  # pragma: no cover - only in odd installs
            out[pkg] = "not installed"
    return out


@dataclass
class RunFolder:
    """A results folder; created on first write, never before."""

    path: Path
    command: str = ""
    inputs: dict = field(default_factory=dict)
    _t0: float = field(default_factory=time.perf_counter)
    _timings: dict = field(default_factory=dict)

    def __post_init__(self):
        self.path = Path(self.path)

    def ensure(self) -> Path:
        self.path.mkdir(parents=True, exist_ok=True)
        return self.path

    def file(self, name: str) -> Path:
        """Path of a file inside the folder (the folder is created)."""
        return self.ensure() / name

    def timing(self, name: str, seconds: float) -> None:
        self._timings[name] = seconds

    def write_json(self, name: str, data) -> Path:
        p = self.file(name)
        tmp = p.with_suffix(p.suffix + ".tmp")
        tmp.write_text(dumps(data) + "\n")
        tmp.replace(p)  # atomic: a crash never leaves a truncated summary
        return p

    def log(self, line: str) -> Path:
        """Append one time-stamped line to the folder's ``run.log`` (settings, versions,
        warnings of a run: cli/runlog.py)."""
        p = self.file("run.log")
        with p.open("a", encoding="utf-8") as f:
            f.write(f"{_utc()} {line}\n")
        return p

    def write_summary(self, summary: dict) -> Path:
        return self.write_json("summary.json", summary)

    def write_manifest(self, extra: dict | None = None) -> Path:
        manifest = {
            "command": self.command,
            "argv": sys.argv,
            "inputs": self.inputs,
            "versions": versions(),
            "timings_s": {**self._timings, "total": time.perf_counter() - self._t0},
            "written_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        }
        if extra:
            manifest.update(extra)
        return self.write_json("manifest.json", manifest)


def safe_name(name: str, field: str = "name") -> str:
    """``name`` if it can be one path component: letters, digits, '.', '_', '-', starting
    with a letter or digit, at most 100 characters (no separators, no '..', not empty);
    InputError naming ``field`` otherwise."""
    if not isinstance(name, str) or not SAFE_NAME.fullmatch(name):
        raise InputError(
            field,
            name,
            "must be a plain file name (letters, digits, '.', '_', "
            "'-'; starting with a letter or digit; at most 100 characters)",
        )
    return name


def make_folder(path: str | Path, field: str = "--output") -> Path | None:
    """Create ``path`` (and its parents) if missing; returns the outermost folder created
    (None if ``path`` existed). A path that cannot be a folder (under a file, read-only,
    /proc) is an InputError naming ``field``."""
    path = Path(path)
    if path.is_dir():
        return None
    if path.exists():
        raise InputError(field, str(path), "is a file, not a folder")
    top = path
    while not top.parent.exists() and top.parent != top:
        top = top.parent
    try:
        path.mkdir(parents=True)
    except OSError as exc:
        raise InputError(field, str(path), f"cannot be created ({exc.strerror or exc})") from exc
    return top


def _remove_created(path: Path, top: Path) -> None:
    """Remove ``path`` and its parents up to ``top`` where they are empty."""
    while True:
        try:
            path.rmdir()
        except OSError:
            return
        if path == top:
            return
        path = path.parent


_held: dict[Path, int] = {}  # folders this process has locked -> the lock file's descriptor


@contextlib.contextmanager
def folder_lock(path: str | Path, field: str = "--output"):
    """Hold the folder's run lock for the ``with`` block. Nested use within a process (the
    CLI holds it, the time loop asks again) is a no-op. InputError naming ``field`` if the
    folder cannot be written, or if another process holds the lock (its pid is given)."""
    key = Path(path).resolve()
    if key in _held or fcntl is None:
        yield
        return
    fd = _held[key] = _acquire(key, path, field)
    try:
        yield
    finally:
        del _held[key]
        with contextlib.suppress(OSError):
            os.unlink(key / LOCK)  # while still held: no one else can have it now
        os.close(fd)


def _acquire(key: Path, shown, field: str) -> int:
    lock = key / LOCK
    while True:
        try:
            fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise InputError(
                field, str(shown), f"cannot be written ({exc.strerror or exc})"
            ) from exc
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
            os.close(fd)
            raise InputError(
                field,
                str(shown),
                f"another run (pid {holder}) is writing this "
                "folder; wait for it to finish or choose another folder",
            ) from None
        # The previous holder unlinks the file as it lets go: if that happened between our
        # open and our lock, we hold a lock on a file no one else will see; try again.
        try:
            same = os.path.samestat(os.fstat(fd), os.stat(lock))
        except FileNotFoundError:
            same = False
        if same:
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
            return fd
        os.close(fd)


def run_identity(design, preset: str | None, loading: str | None) -> dict:
    """What a resume must match: the design's name, the preset, the loading and a hash of
    the design at that preset (its end time left out, since a resume may extend it)."""
    d = design if preset is None else design.at_resolution(preset)
    data = _jsonable(d.to_dict())
    data.get("run", {}).pop("end_time", None)
    digest = hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:16]
    return {
        "design": design.name,
        "preset": preset or "default",
        "loading": loading or d.resolution.loading,
        "design_sha256": digest,
    }


def _entries(path: Path) -> list[str]:
    return sorted(p.name for p in path.iterdir() if p.name != LOCK)


def _clear(path: Path) -> None:
    for p in path.iterdir():
        if p.name == LOCK:
            continue
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p)
        else:
            p.unlink()


@contextlib.contextmanager
def claim_run_folder(
    path: str | Path, identity: dict, *, resume: bool = False, overwrite: bool = False
):
    """Make ``path`` this run's folder for the ``with`` block, before any work: create it
    (InputError if it cannot be written), lock it (InputError if another run writes it),
    then for a fresh run require it empty, or with ``overwrite`` a previous run's folder,
    which is cleared; a resume requires the folder to exist and, where it names one, the
    same case (``identity``, :func:`run_identity`). A fresh run that fails before writing
    anything leaves no folder behind."""
    path = Path(path)
    if resume and not path.is_dir():
        raise InputError("--resume", str(path), "no such run folder")
    created = make_folder(path)
    try:
        with folder_lock(path):
            if resume:
                _check_identity(path, identity)
            else:
                _prepare_fresh(path, overwrite)
                (path / MARKER).write_text(
                    dumps({**identity, "pid": os.getpid(), "started_utc": _utc()}) + "\n"
                )
            try:
                yield path
            except BaseException:
                if not resume and _entries(path) == [MARKER]:  # nothing written: undo
                    (path / MARKER).unlink()
                raise
    except BaseException:
        if created is not None and path.is_dir() and not _entries(path):
            _remove_created(path, created)
        raise


def _prepare_fresh(path: Path, overwrite: bool) -> None:
    names = _entries(path)
    if not names:
        return
    if not any(n in RUN_FILES for n in names):
        raise InputError(
            "--output",
            str(path),
            f"holds files that are not a rockblast run "
            f"({', '.join(names[:3])}{' …' if len(names) > 3 else ''}); "
            "choose a new or empty folder",
        )
    if not overwrite:
        raise InputError(
            "--output",
            str(path),
            f"holds another run ({_describe_run(path)}); "
            "pass --overwrite to replace it or --resume to continue it",
        )
    _clear(path)


def _describe_run(path: Path) -> str:
    try:
        m = json.loads((path / MARKER).read_text())
        return f"design {m.get('design')!r}, preset {m.get('preset')!r}"
    except (OSError, ValueError, AttributeError):
        return "its files: " + ", ".join(n for n in _entries(path) if n in RUN_FILES)


def _check_identity(path: Path, identity: dict) -> None:
    try:
        saved = json.loads((path / MARKER).read_text())
    except FileNotFoundError:
        return  # a folder written through the Python API: the checkpoint is checked instead
    except (OSError, ValueError) as exc:
        raise InputError("--resume", str(path / MARKER), f"cannot be read ({exc})") from exc
    diff = [
        f"{k}: the folder's run has {saved.get(k)!r}, this run {v!r}"
        for k, v in identity.items()
        if saved.get(k) != v
    ]
    if diff:
        raise InputError(
            "--resume",
            str(path),
            "the folder holds a run of another case (" + "; ".join(diff) + ")",
        )


def _utc() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
