"""The time loop shared by every solver: dt control, outputs, monitors, checkpoints, resume.

It drives any object that implements :class:`rockblast.run.protocol.Solver`.

Determinism: the step size depends only on ``solver.stable_dt()``, the current time and the
output schedule (``t0 + k·interval``, then ``end_time``), never on wall time or on when
checkpoints are written; checkpoints hold the solver's state and the loop's (output times,
monitor histories), and everything else the loop keeps is recomputed from those. Hence a
run resumed from any checkpoint repeats the uninterrupted run bit for bit (same machine,
same thread count), snapshots and monitor histories included.
"""

from __future__ import annotations

import signal
import threading
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rockblast.errors import InputError, InstabilityError
from rockblast.io.hdf5 import StorageOptions
from rockblast.io.runfolder import RunFolder, folder_lock, make_folder
from rockblast.run.checkpoint import CheckpointError
from rockblast.run.diagnostics import write_instability
from rockblast.run.monitors import Monitor, Sample
from rockblast.run.outputs import RunOutputs, material_names
from rockblast.run.progress import Progress
from rockblast.run.step import choose_dt, guarded_step  # noqa: F401  (choose_dt re-exported)
from rockblast.units import parse_quantity


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C (SIGINT): the step in progress was finished and a checkpoint written."""

    def __init__(self, time: float, step: int, checkpoint: Path):
        self.time, self.step, self.checkpoint = time, step, Path(checkpoint)
        super().__init__(
            f"interrupted at t = {time:.6e} s (step {step}); checkpoint written to "
            f"{checkpoint}; continue with resume=True (rockblast ... --resume)"
        )


@dataclass
class RunResult:
    completed: bool  # reached end_time or its stop criterion (False: stopped by max_steps)
    time: float
    step: int
    steps_taken: int  # steps taken by this call
    output_times: list[float]  # every snapshot's time, in order (resumed runs included)
    wall_s: float
    folder: Path
    snapshots: Path
    xdmf: Path
    checkpoint: Path
    monitor_csv: dict[str, Path] = field(default_factory=dict)
    monitors_h5: Path | None = None
    resumed_from_s: float | None = None
    stopped: str | None = None  # why the stop criterion ended the run before end_time

    def summary(self) -> dict:
        return {
            "completed": self.completed,
            "end_time_s": self.time,
            "steps": self.step,
            "steps_this_run": self.steps_taken,
            "snapshots": len(self.output_times),
            "wall_time_s": self.wall_s,
            "resumed_from_s": self.resumed_from_s,
            "stopped_early": self.stopped,
        }


def output_time(t0: float, interval: float, end_time: float, k: int) -> float:
    """Time of output ``k``: t0 + k·interval, or ``end_time`` once that is reached (a grid
    time within 1e-9 intervals of the end counts as the end)."""
    t = t0 + k * interval
    return end_time if t >= end_time - 1e-9 * interval else t


class _Sigint:
    """First Ctrl-C asks the loop to stop after the current step; a second one stops now."""

    def __init__(self):
        self.requested = False
        self._prev = None

    def _handler(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self._prev = signal.signal(signal.SIGINT, self._handler)
        return self

    def __exit__(self, *exc):
        if self._prev is not None:
            signal.signal(signal.SIGINT, self._prev)


def _seconds(value, field: str, allow_none: bool = False) -> float | None:
    """Seconds from a number or a string with a unit ("25 ms", "10 min")."""
    if value is None and allow_none:
        return None
    if isinstance(value, np.generic):
        value = value.item()
    return parse_quantity(value, "time", field)


def _check_args(
    end_time,
    output_interval,
    checkpoint_every_s,
    checkpoint_every_steps,
    max_steps,
    checkpoint_interval,
):
    end_time = _seconds(end_time, "end_time")
    output_interval = _seconds(output_interval, "output_interval")
    checkpoint_every_s = _seconds(checkpoint_every_s, "checkpoint_every_s", allow_none=True)
    checkpoint_interval = _seconds(checkpoint_interval, "checkpoint_interval", allow_none=True)
    if not output_interval > 0:
        raise InputError("output_interval", output_interval, "must be positive")
    for name, v in (
        ("checkpoint_every_s", checkpoint_every_s),
        ("checkpoint_interval", checkpoint_interval),
    ):
        if v is not None and not (v > 0 and np.isfinite(v)):
            raise InputError(name, v, "must be a positive time or None")
    for name, v, low in (
        ("checkpoint_every_steps", checkpoint_every_steps, 1),
        ("max_steps", max_steps, 0),
    ):
        if v is not None and (not isinstance(v, int | np.integer) or v < low):
            raise InputError(name, v, f"must be a whole number >= {low} (or None)")
    return end_time, output_interval, checkpoint_every_s, checkpoint_interval


def _next_index(t0: float, interval: float, time: float) -> int:
    """Index k of the first grid time t0 + k·interval after ``time`` (a grid time within
    1e-9 intervals of ``time`` counts as reached)."""
    k = max(0, int(np.floor((time - t0) / interval)) - 1)
    while t0 + k * interval <= time + 1e-9 * interval:
        k += 1
    return k


class _Runner:
    """One run: the schedule, the step with its dt control, and what follows each step."""

    def __init__(
        self,
        solver,
        end_time,
        interval,
        out: RunOutputs,
        monitors,
        on_output,
        checkpoint_interval=None,
        energy=None,
        stop_when=None,
    ):
        self.solver, self.end_time, self.interval = solver, end_time, interval
        self.stop_when, self.stopped = stop_when, None
        self.energy = energy  # e.g. simulation.energy.EnergyRecorder (None: not recorded)
        self.out, self.monitors, self.on_output = out, monitors, on_output
        self.ckpt_interval = checkpoint_interval
        self.t0 = float(solver.time)
        self.output_times: list[float] = []
        self.k = 0  # index in the schedule of the next output
        self.kc = 0  # index of the next simulated-time checkpoint t0 + kc·checkpoint_interval
        self.last_dt = self.dt_stable = float("nan")

    def loop_state(self) -> dict:
        return {
            "format": 1,
            "t0": self.t0,
            "output_interval": self.interval,
            "end_time": self.end_time,
            "output_times": np.asarray(self.output_times, dtype=np.float64),
            "stopped": self.stopped or "",
            "monitors": {m.name: m.get_state() for m in self.monitors},
            **({"energy": self.energy.get_state()} if self.energy is not None else {}),
        }

    def _output(self, sample: Sample, requested: float) -> None:
        s = self.solver
        # element systems (an FEM far field) are written beside the particles
        meshes = s.mesh_fields() if hasattr(s, "mesh_fields") else None
        index = self.out.snapshot(sample.fields, s.time, s.step_count, requested, meshes)
        self.output_times.append(float(s.time))
        if self.energy is not None:
            self.energy.record(s)
            self.out.write_energy(self.energy.columns, self.energy.table())
        if self.on_output is not None:
            self.on_output(index, s.time, sample.fields)

    def start_fresh(self) -> None:
        s = self.solver
        if not self.end_time > s.time:
            raise InputError(
                "end_time", self.end_time, f"must be later than the start time {s.time!r} s"
            )
        self.out.clear()
        self.out.open(fresh=True, count=0)
        s.check()
        if self.energy is not None:
            self.energy.start(s)
        sample = Sample(s.fields())
        for m in self.monitors:
            m.start(sample)
            m.record(s.time, s.step_count, sample)
        self._output(sample, s.time)
        self.out.checkpoint(s, self.loop_state())

    def resume(self) -> float:
        loop = self.out.restore(self.solver, self.monitors, self.interval)
        t = float(self.solver.time)
        if self.end_time < t:  # checked before the snapshots after the checkpoint are dropped
            raise InputError(
                "end_time",
                self.end_time,
                f"is before the checkpoint's time {t!r} s: a resumed run goes on "
                "from the checkpoint, so nothing would run",
            )
        self.t0 = float(loop["t0"])
        self.output_times = [float(t) for t in np.atleast_1d(loop["output_times"])]
        self.stopped = str(loop.get("stopped", "")) or None  # a finished run stays finished
        if self.energy is not None:
            if "energy" not in loop:
                raise CheckpointError(
                    self.out.ckpt, "its loop state has no energy record (an older run)"
                )
            self.energy.set_state(loop["energy"])
        self.out.open(fresh=False, count=len(self.output_times))
        if self.energy is not None:
            self.out.write_energy(self.energy.columns, self.energy.table())
        self.out.retire_instability()
        return t

    def seek(self) -> None:
        """Point ``k`` at the first scheduled output after the current time, and ``kc`` at
        the first simulated-time checkpoint after it."""
        self.k = 0
        while True:
            tk = output_time(self.t0, self.interval, self.end_time, self.k)
            if tk > self.solver.time + 1e-9 * self.interval or tk >= self.end_time:
                break
            self.k += 1
        if self.ckpt_interval is not None:
            self.kc = _next_index(self.t0, self.ckpt_interval, self.solver.time)

    def checkpoint_due(self) -> bool:
        """Whether the step just taken reached the next simulated-time checkpoint
        t0 + kc·checkpoint_interval; then ``kc`` moves past the current time. Steps are not
        shortened to land on it, so the interval does not change the run: the checkpoint
        holds the state after the first step at or beyond its time (with an interval that
        is a multiple of output_interval, exactly that snapshot's state)."""
        ci = self.ckpt_interval
        if ci is None or self.solver.time < self.t0 + self.kc * ci - 1e-9 * ci:
            return False
        self.kc = _next_index(self.t0, ci, self.solver.time)
        return True

    def _before(self, dt: float, dt_stable: float) -> None:
        self.last_dt, self.dt_stable = dt, dt_stable  # for the instability diagnostic
        if self.energy is not None:
            self.energy.before_step(self.solver, dt)

    def step(self) -> None:
        """One step of dt = min(stable dt, time to the next output), then the instability
        check, the snapshot if an output time was reached, and the monitors due."""
        s = self.solver
        target = output_time(self.t0, self.interval, self.end_time, self.k)
        self.last_dt = self.dt_stable = float("nan")
        dt, _, hit = guarded_step(s, target, self._before)
        if self.energy is not None:
            self.energy.after_step(s, dt)
        sample = None
        if hit:
            sample = Sample(s.fields())
            self._output(sample, target)
            self.k += 1
            # judged at snapshots only, from checkpointed histories: a resumed run stops
            # at the very same step
            if self.stop_when is not None:
                self.stopped = self.stop_when(float(s.time), self.monitors) or None
        final = s.time >= self.end_time or self.stopped is not None
        due = [m for m in self.monitors if final or m.due(s.step_count)]
        if due:
            sample = sample or Sample(s.fields())
            for m in due:
                m.record(s.time, s.step_count, sample)


def run(
    solver,
    end_time: float,
    output_interval: float,
    folder: RunFolder | str | Path,
    monitors: Sequence[Monitor] = (),
    checkpoint_every_s: float | None = 600.0,
    checkpoint_every_steps: int | None = None,
    progress: bool = True,
    resume: bool = False,
    max_steps: int | None = None,
    on_output: Callable[[int, float, dict], None] | None = None,
    output_fields: Sequence[str] | None = None,
    progress_stream=None,
    checkpoint_interval: float | None = None,
    storage: StorageOptions | None = None,
    energy=None,
    stop_when: Callable[[float, Sequence[Monitor]], str | None] | None = None,
) -> RunResult:
    """Advance ``solver`` to ``end_time``, writing snapshots every ``output_interval`` (they
    land exactly on ``t0 + k·interval`` and on ``end_time``), sampling ``monitors``,
    checkpointing every ``checkpoint_interval`` of simulated time (after the first step that
    reaches ``t0 + k·checkpoint_interval``), every ``checkpoint_every_s`` seconds of wall
    time and/or every ``checkpoint_every_steps`` steps, and on Ctrl-C (then
    :class:`RunInterrupted` is raised). Times may be numbers (s) or strings with units
    ("25 ms", "10 min").

    ``resume=True`` continues from the folder's checkpoint (``monitors`` must have the same
    names; their histories come from the checkpoint); a missing folder, a damaged or
    foreign checkpoint (:class:`rockblast.run.checkpoint.CheckpointError`) and an
    ``end_time`` before the checkpoint's time are input errors, raised before anything is
    written. The folder is locked (``io.runfolder.folder_lock``) while the loop writes it.
    On instability the state is not checkpointed, ``instability.json`` is written and the
    :class:`InstabilityError` re-raised. ``max_steps`` caps the steps of this call (a
    checkpoint is written, ``completed=False``). ``on_output(index, time, fields)`` is
    called after each snapshot is written; ``output_fields`` limits the snapshot fields
    (``x`` is always written); ``storage`` sets their precision and compression
    (:class:`rockblast.io.hdf5.StorageOptions`; checkpoints stay float64 whatever it says).
    ``energy``: a recorder (``rockblast.simulation.energy.EnergyRecorder``) whose balance is
    integrated every step, written to ``energy.csv`` at every output and checkpointed.
    ``stop_when(time, monitors)``: asked after each snapshot; a non-empty reason ends the
    run there (every monitor sampled at that step, a checkpoint written, ``completed``
    true and ``stopped`` the reason), e.g. the steady hand-off of a blast.
    """
    wall0 = _time.perf_counter()
    end_time, output_interval, checkpoint_every_s, checkpoint_interval = _check_args(
        end_time,
        output_interval,
        checkpoint_every_s,
        checkpoint_every_steps,
        max_steps,
        checkpoint_interval,
    )
    folder = folder if isinstance(folder, RunFolder) else RunFolder(Path(folder), command="run")
    monitors = list(monitors)
    names = [m.name for m in monitors]
    if len(set(names)) != len(names):
        raise InputError("monitors", names, "monitor names must be unique")
    if resume and not folder.path.is_dir():  # and do not create it
        raise InputError("resume", str(folder.path), "no such run folder to resume")
    make_folder(folder.path, "folder")
    with folder_lock(folder.path, "folder"):
        out = RunOutputs(folder, monitors, output_fields, storage, material_names(solver))
        r = _Runner(
            solver,
            end_time,
            output_interval,
            out,
            monitors,
            on_output,
            checkpoint_interval,
            energy,
            stop_when,
        )
        resumed_from, steps_taken = None, 0
        try:
            if resume:
                resumed_from = r.resume()
            else:
                r.start_fresh()
            r.seek()
            steps_taken = _advance(
                r, max_steps, checkpoint_every_s, checkpoint_every_steps, progress, progress_stream
            )
            out.checkpoint(solver, r.loop_state())
        except InstabilityError as exc:
            write_instability(
                folder,
                exc,
                solver,
                last_dt=r.last_dt,
                stable_dt=r.dt_stable,
                checkpoint=out.last_ckpt,
            )
            if out.writer is not None:
                out.flush_monitors()
            raise
    wall = _time.perf_counter() - wall0
    folder.timing("run_loop", wall)
    return RunResult(
        completed=bool(solver.time >= end_time or r.stopped is not None),
        time=float(solver.time),
        step=int(solver.step_count),
        steps_taken=steps_taken,
        output_times=list(r.output_times),
        wall_s=wall,
        folder=folder.path,
        snapshots=out.h5,
        xdmf=out.xdmf,
        checkpoint=out.ckpt,
        monitor_csv=out.monitor_csv(),
        monitors_h5=out.monitors_h5(),
        resumed_from_s=resumed_from,
        stopped=r.stopped,
    )


def _advance(
    r: _Runner, max_steps, checkpoint_every_s, checkpoint_every_steps, progress, progress_stream
) -> int:
    """Step to the end time (or ``max_steps``), checkpointing when due and on Ctrl-C;
    returns the number of steps taken."""
    solver, out = r.solver, r.out
    steps_taken = 0
    wall_ckpt, step_ckpt = _time.perf_counter(), solver.step_count
    bar = Progress(r.t0, r.end_time, enabled=progress, stream=progress_stream)
    with _Sigint() as sigint:
        try:
            while solver.time < r.end_time and r.stopped is None:
                if max_steps is not None and steps_taken >= max_steps:
                    break
                r.step()
                steps_taken += 1
                simulated = r.checkpoint_due()  # always called: it moves the schedule on
                if (
                    sigint.requested
                    or simulated
                    or (
                        checkpoint_every_s is not None
                        and _time.perf_counter() - wall_ckpt >= checkpoint_every_s
                    )
                    or (
                        checkpoint_every_steps is not None
                        and solver.step_count - step_ckpt >= checkpoint_every_steps
                    )
                ):
                    out.checkpoint(solver, r.loop_state())
                    wall_ckpt, step_ckpt = _time.perf_counter(), solver.step_count
                bar.update(solver.time, solver.step_count, r.last_dt)
                if sigint.requested:
                    raise RunInterrupted(solver.time, solver.step_count, out.ckpt)
        finally:
            bar.update(solver.time, solver.step_count, r.last_dt, force=True)
            bar.close()
    return steps_taken
