"""One blast, end to end, in named stages: build (design → case), simulate (the case's
systems stepped by the run loop to the hand-off), analyse (hand-off, flight, pile, face
response, energy, fragmentation), report.

A section design (rockblast.design.section: a plane section of bonded-particle rock, the
DEM) goes through the same stages: build (assembly.section: the bonded DEM case), simulate
(its DEM system stepped by the same run loop, its energy books recorded every step by
simulation.books), analyse (analysis.bonded: bond breaks, cracks, fragments), report.

This is the single setup path that ``rockblast run``, the sweeps, calibration, the
examples and the tests share. Everything is written into one run folder
(``io.runfolder``): snapshots (HDF5 + XDMF), monitor histories, checkpoints,
``summary.json``, ``manifest.json`` and, when the report package is present, plots and
``report.md``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rockblast.analysis.bonded import section_outcomes
from rockblast.analysis.steady import steady_reason
from rockblast.assembly import build_case
from rockblast.assembly.section import build_section_case
from rockblast.blast import outcomes
from rockblast.design import load_design
from rockblast.design.control import handoff_time as design_handoff
from rockblast.design.section import SectionDesign
from rockblast.errors import InputError
from rockblast.io.csv import write_history_csv
from rockblast.io.hdf5 import StorageOptions
from rockblast.io.runfolder import RunFolder
from rockblast.run import run
from rockblast.run.monitors import ClusterMonitor, PointMonitor
from rockblast.simulation.books import BookRecorder
from rockblast.simulation.energy import EnergyRecorder

try:  # plots and report.md need the report package (and matplotlib)
    from rockblast.report import write_report
    from rockblast.report.section import write_section_report
except ImportError:  # pragma: no cover - report package absent
    write_report = write_section_report = None

DEFAULT_MONITOR_SAMPLES = 4000  # cluster samples over a run when the design sets no interval


def _steady_stop(steady, monitors, energy):
    """``[run.steady_handoff]`` as the run loop's stop criterion: the face clusters'
    histories and the particles' kinetic energy at the snapshots
    (rockblast.analysis.steady)."""
    clusters = [m for m in monitors if isinstance(m, ClusterMonitor)]
    if not clusters:
        raise InputError(
            "run.steady_handoff", None, "needs face clusters: cluster monitors in the design"
        )
    col = energy.columns.index("kinetic_J")

    def stop(now, _monitors):
        hist = [m.history() for m in clusters]
        dim = (hist[0].shape[1] - 3) // 2  # time, step, x, v, mass
        faces = [(h[:, 0], h[:, 2 + dim : 2 + 2 * dim]) for h in hist if h.shape[0] >= 8]
        if len(faces) < len(clusters):
            return None
        table = energy.table()
        return steady_reason(
            now, faces, (table[:, 0], table[:, col]), float(steady.span), float(steady.tolerance)
        )

    return stop


def _monitors(case, every: int):
    out = []
    for name, ms in case.monitors.items():
        if ms.kind == "cluster":
            out.append(ClusterMonitor(name, ms.ids, every=every))
        else:
            for k, pt in enumerate(np.atleast_2d(ms.points)):
                label = name if len(ms.points) == 1 else f"{name}_{k}"
                # gauges: velocity, pressure and the stress tensor (report.gauges)
                out.append(PointMonitor(label, pt, fields=("v", "p", "stress"), every=every))
    return out


@dataclass
class Built:
    """Stage 1's product: the design as given, at its resolution, and the case."""

    design: object  # as given (its name, its presets)
    resolved: object  # at the chosen resolution (the run's parameters)
    preset: str | None
    options: dict  # what build_case was given
    case: object  # assembly.BlastCase


@dataclass
class Simulated:
    """Stage 2's product: the simulation at the hand-off and what the loop recorded."""

    simulation: object
    particles: object  # the particle system the analysis reads (SPH)
    result: object  # run.RunResult
    monitors: list
    energy: EnergyRecorder
    folder: RunFolder
    x0: np.ndarray  # pre-blast positions in stable-id order
    end_time: float


def build(design, preset=None, overrides=None, loading=None) -> Built:
    """Stage 1: the design (or the path of its TOML file) at its resolution, and the case
    (:func:`rockblast.assembly.build_case`; ``overrides`` are its options)."""
    if isinstance(design, str | Path):
        design = load_design(design)
    d = design if preset is None else design.at_resolution(preset)
    if isinstance(design, SectionDesign):
        if loading is not None or overrides:
            what = "--loading" if loading is not None else "overrides"
            raise InputError(what, loading or overrides, "a section design sets its holes' loading")
        return Built(design, d, preset, {}, build_section_case(design, preset))
    opts = dict(overrides or {})
    opts["loading"] = loading or opts.get("loading") or d.resolution.loading
    return Built(design, d, preset, opts, build_case(design, preset, **opts))


def simulate(
    built: Built,
    output,
    *,
    end_time=None,
    handoff_time=None,
    resume=False,
    progress=False,
    checkpoint_every_s=600.0,
    loop=run,
) -> Simulated:
    """Stage 2: the case's systems (chosen from the design: SPH near field with its loads,
    the FEM far field when designed) stepped by ``loop`` (the run loop,
    :func:`rockblast.run.run`) to the hand-off, into the run folder ``output``."""
    d, case = built.resolved, built.case
    if isinstance(d, SectionDesign):
        return _simulate_section(built, output, end_time, resume, progress, checkpoint_every_s,
                                 loop)  # fmt: skip
    sim = case.simulation()
    particles = sim.system("sph")
    # a lone system is run as itself (same steps, and its checkpoint keeps its layout)
    stepped = sim if len(sim.systems) > 1 else particles
    t_end = float(end_time if end_time is not None else d.run.end_time)
    if not t_end > 0.0:
        raise InputError("run.end_time", t_end, "must be a positive time")
    t_sph = sph_end_time(built.design, built.preset, end_time, handoff_time)
    x0 = case.state.x[np.argsort(case.state.id, kind="stable")].copy()
    interval = d.run.monitor_interval or t_sph / DEFAULT_MONITOR_SAMPLES
    monitors = _monitors(case, max(1, int(round(interval / stepped.stable_dt()))))
    energy = EnergyRecorder(stepped)
    steady = d.run.steady_handoff  # checked before the run folder is touched
    stop = None if steady is None else _steady_stop(steady, monitors, energy)
    folder = RunFolder(
        Path(output),
        command="run",
        inputs={"design": d.to_dict(), "preset": built.preset, "options": built.options},
    )
    out = d.run.output  # [run.output]: fields, precision, compression (docs/output.md)
    res = loop(
        stepped,
        t_sph,
        min(d.run.output_interval or t_sph / 20, t_sph),
        folder,
        monitors,
        checkpoint_every_s=checkpoint_every_s,
        progress=progress,
        resume=resume,
        checkpoint_interval=d.run.checkpoint_interval,
        output_fields=out.selected(),
        storage=StorageOptions(precision=out.precision, compress=out.compression),
        energy=energy,
        stop_when=stop,
    )
    return Simulated(sim, particles, res, monitors, energy, folder, x0, t_end)


def _simulate_section(built, output, end_time, resume, progress, checkpoint_every_s, loop):
    """Stage 2 of a section design: its DEM system (with its boundary and hole loads)
    stepped by the run loop to the end time (the design's, at its scale), the energy books
    recorded every step (simulation.books)."""
    d, case = built.resolved, built.case
    sim = case.simulation()
    (system,) = sim.systems
    t_end = float(end_time if end_time is not None else d.run.end_time * d.scale)
    if not t_end > 0.0:
        raise InputError("run.end_time", t_end, "must be a positive time")
    folder = RunFolder(
        Path(output),
        command="run",
        inputs={"design": d.to_dict(), "preset": built.preset, "options": built.options},
    )
    books = BookRecorder(system)
    res = loop(
        system,
        t_end,
        min(d.run.output_interval * d.scale, t_end),
        folder,
        [],
        checkpoint_every_s=checkpoint_every_s,
        progress=progress,
        resume=resume,
        energy=books,
    )
    return Simulated(sim, system, res, [], books, folder, case.x0, t_end)


def _analyse_section(built: Built, run_: Simulated) -> dict:
    """Stage 3 of a section design: the books, bond breaks and cracks, fragments;
    ``cracks.csv`` and ``fragments.csv`` in the run folder (docs/output.md)."""
    case, system, res = built.case, run_.particles, run_.result
    grid = np.linspace(0.0, float(system.time), 41)
    found, tables = section_outcomes(system, run_.x0, case.model.holes, grid)
    path = run_.folder.path
    crack_cols = ["time_s", "shear", "x0_m", "y0_m", "x1_m", "y1_m"]
    write_history_csv(path / "cracks.csv", crack_cols, tables["cracks"])
    write_history_csv(path / "fragments.csv", ["area_m2", "discs"], tables["fragments"])
    return {
        "case": built.design.name,
        "preset": built.preset or "default",
        "model": "bonded_dem",
        "particles": int(system.state.n),
        "steps": int(system.step_count),
        "end_time_s": float(system.time),
        "wall_s": float(res.wall_s),
        "particle_updates_per_s": float(system.state.n * res.steps_taken / max(res.wall_s, 1e-9)),
        "dt_s": float(system.stable_dt()),
        "section": case.describe(),
        "energy": run_.energy.final(),
        **found,
    }


def analyse(built: Built, run_: Simulated) -> dict:
    """Stages 3 and 4: the hand-off (fragments flown to landing, the pile) and the
    analysis of the record (face response, energy, fragmentation, face profiles, the
    design's empirical outcomes); returns the summary."""
    if isinstance(built.resolved, SectionDesign):
        return _analyse_section(built, run_)
    design, d, case = built.design, built.resolved, built.case
    solver, res = run_.particles, run_.result
    summary: dict = {
        "case": design.name,
        "preset": built.preset or "default",
        "particles": int(solver.state.n),
        "steps": int(solver.step_count),
        "end_time_s": max(run_.end_time, float(solver.time)),
        "handoff_time_s": float(solver.time),
        "handoff_reason": res.stopped or "fixed",  # [run.steady_handoff]: why it ended
        "wall_s": float(res.wall_s),
        "particle_updates_per_s": float(solver.state.n * res.steps_taken / max(res.wall_s, 1e-9)),
        "far_field": outcomes.far_field_summary(run_.simulation, res),
        "materials": case.describe().get("materials", {}),
        "face": outcomes.face_results(design, case, run_.monitors),
        "energy": run_.energy.final(),  # the balance at hand-off (energy.csv: over time)
    }
    summary.update(outcomes.fragments_and_flight(design, solver, case, run_.folder.path, run_.x0))
    summary.update(outcomes.design_outcomes(d))
    profiles = outcomes.face_profiles(d, case, run_.folder.path)
    if profiles is not None:
        summary["face_profiles"] = profiles
    return summary


def run_blast(
    design,
    *,
    preset: str | None = None,
    output: str | Path,
    progress: bool = False,
    overrides: dict | None = None,
    loading: str | None = None,
    end_time: float | None = None,
    handoff_time: float | None = None,
    resume: bool = False,
    report: bool = True,
    checkpoint_every_s: float = 600.0,
) -> dict:
    """Run ``design`` (a :class:`rockblast.design.Design` or a path to its TOML file) and
    return the summary dict written to ``output/summary.json``: :func:`build`,
    :func:`simulate`, :func:`analyse` (hand-off and analysis), then the report.

    ``overrides``: options passed to :func:`rockblast.assembly.build_case` (``loading``,
    ``charge_scaling``, ``h_factor`` …). The SPH phase runs to the hand-off time
    (:func:`rockblast.design.control.handoff_time`: the preset's, else ``run.handoff_time``,
    else the end time), then the fragments fly on to landing. ``end_time`` overrides the
    design's end time (a hand-off after it is cut to it); ``handoff_time`` overrides the
    hand-off.
    """
    t_start = time.perf_counter()
    built = build(design, preset, overrides, loading)
    run_ = simulate(
        built,
        output,
        end_time=end_time,
        handoff_time=handoff_time,
        resume=resume,
        progress=progress,
        checkpoint_every_s=checkpoint_every_s,
    )
    summary = analyse(built, run_)
    folder = run_.folder
    folder.timing("total", time.perf_counter() - t_start)
    folder.write_summary(summary)
    folder.write_manifest({"run": run_.result.summary()})
    if report:
        _report(folder, built.design, summary)
    return summary


def sph_end_time(design, preset=None, end_time=None, handoff_time=None) -> float:
    """End of the SPH phase: ``handoff_time`` if given (≤ the end time), else the design's
    (:func:`rockblast.design.control.handoff_time`, counted from the last firing time)."""
    if isinstance(design, SectionDesign):  # no hand-off: the DEM runs to the end
        d = design if preset is None else design.at_resolution(preset)
        return float(end_time if end_time is not None else d.run.end_time * d.scale)
    t_end = float(end_time if end_time is not None else design.run.end_time)
    if handoff_time is None:
        fire = np.asarray(design.firing_times(), float)
        last = float(fire.max()) if fire.size else 0.0
        return design_handoff(design.run, design.resolution, preset, end_time, last)
    if not 0.0 < handoff_time <= t_end:
        raise InputError(
            "handoff_time",
            handoff_time,
            f"must be a positive time no later than the end time ({t_end:g} s)",
        )
    return float(handoff_time)


def _report(folder: RunFolder, design, summary: dict) -> None:
    """Plots and report.md, when the report package is installed in this tree."""
    if write_report is None:
        return
    if isinstance(design, SectionDesign):
        write_section_report(folder.path, summary, design=design)
    else:
        write_report(folder.path, summary, design=design)
