"""One blast, end to end: design → particles → SPH → analysis → summary and report.

This is the single setup path that ``rockblast run``, the sweeps, calibration, the
examples and the tests share. Everything is written into one run folder
(``io.runfolder``): snapshots (HDF5 + XDMF), monitor histories, checkpoints,
``summary.json``, ``manifest.json`` and, when the report package is present, plots and
``report.md``.
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path

import numpy as np

from rockblast.errors import InputError
from rockblast.io.runfolder import RunFolder

DEFAULT_MONITOR_SAMPLES = 4000  # cluster samples over a run when the design sets no interval


def _monitors(case, every: int):
    from rockblast.run.monitors import ClusterMonitor, PointMonitor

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


def _face_results(design, case, monitors) -> list[dict]:
    """Steady velocity and response times of every face cluster (Bermejo et al.'s definitions);
    the speed at the end of the record beside them, the only velocity there is when no
    plateau was found (``plateau_found`` false: the steady value is the flattest window's)."""
    from rockblast.analysis.face import displacement_onset_time, face_response, face_speed
    from rockblast.design.derived import point_burden

    rows = []
    centres = design.monitor_points()
    for m in monitors:
        ms = case.monitors.get(m.name)
        if ms is None or ms.kind != "cluster":
            continue
        h = m.history()
        if h.shape[0] < 8:
            continue
        dim = design.dimension
        t = h[:, 0]
        v = h[:, 2 + dim : 2 + 2 * dim]
        try:
            r = face_response(t, v)
        except InputError as exc:  # e.g. a run stopped before the face reached steady speed
            warnings.warn(f"face cluster {m.name}: no steady velocity ({exc})", stacklevel=2)
            continue
        centre = np.asarray(centres[m.name], float).ravel()
        mon = next(d for d in design.monitors if d.name == m.name)
        height = getattr(mon, "face_height", None)
        rows.append(
            {
                "name": m.name,
                "height_m": float(height if height is not None else centre[1]),
                "burden_m": point_burden(design, centre),
                "velocity_m_s": float(r.steady_velocity),
                "response_time_ms": float(r.response_time * 1e3),
                "first_motion_ms": float(r.first_motion * 1e3),
                "displacement_onset_ms": _finite_or_none(
                    displacement_onset_time(t, h[:, 2 : 2 + dim]) * 1e3
                ),
                "plateau_found": bool(r.plateau.found),
                "end_velocity_m_s": float(face_speed(v)[-1]),
                "end_time_ms": float(t[-1] * 1e3),
                "particles": int(ms.ids.size),
            }
        )
    return rows


def _finite_or_none(value) -> float | None:
    """JSON has no NaN: a value that never occurred is null."""
    return float(value) if np.isfinite(value) else None


PROFILE_TIMES = 7  # face profiles drawn over the SPH phase (first and last snapshot among them)


def _face_profiles(design, case, folder) -> dict | None:
    """Rock face profiles at a few snapshot times, in the summary's units."""
    from rockblast.analysis import face_profile_history
    from rockblast.assembly.particles import ROCK
    from rockblast.io.hdf5 import list_snapshots, read_snapshot

    h5 = Path(folder) / "snapshots.h5"
    if design.dimension != 2 or not h5.is_file():
        return None
    infos = list_snapshots(h5)
    if not infos:
        return None
    pick = sorted({int(round(k)) for k in np.linspace(0, len(infos) - 1, PROFILE_TIMES)})
    snaps = [read_snapshot(h5, infos[k].index) for k in pick]
    height = float(design.bench.height)
    width = max(2.0 * float(design.resolution.spacing), height / 24.0)
    hist = face_profile_history(snaps, case.role == ROCK, width, (0.0, height))
    front = [[None if not np.isfinite(v) else float(v) for v in row] for row in hist["front_m"]]
    return {
        "time_ms": [float(t * 1e3) for t in hist["time_s"]],
        "height_m": [float(z) for z in hist["height_m"]],
        "front_m": front,
    }


def _fragments_and_flight(design, solver, case, folder, x0) -> dict:
    """Fragments of the hand-off state flown under gravity and drag down to the ground.

    The ground is ``run.landing_ground`` (floor, lower benches; design/control.py), by
    default the floor level y = 0 continued both ways: a fragment thrown back over the
    bench top is then not stopped there (docs/ballistics.md). A heading's roof
    (y = face height) stops rising fragments (analysis.handoff.roof_impact). Throw and
    flyrock are measured out of the face (+x) from its toe (x = 0 for a heading). ``x0``:
    pre-blast positions in stable-id order, so the throw is the displacement of the flown
    rock's centre of mass from where it lay before the blast to where it landed. The pile
    is ``run.pile``: "collide" settles all the broken rock with the DEM (docs/dem.md);
    ``run.flyrock_time`` adds where the fastest rock is then (``flyrock.at_time``).
    """
    from rockblast.analysis import hand_off, identify_fragments, initial_centroids
    from rockblast.assembly.particles import ROCK

    f = solver.fields()
    order = np.argsort(solver.state.id, kind="stable")
    spacing = solver.state.dx0[order]
    rock = case.role[f["id"]] == ROCK
    frags = identify_fragments(
        f["x"], f["v"], f["mass"], f["rho"], f["damage"], spacing=spacing, mask=rock, ids=f["id"]
    )
    unbroken = _in_situ(design, frags, x0, spacing)
    toe_x = float(design.bench.face[0][0]) if hasattr(design.bench, "face") else 0.0
    ground = design.run.ground_profile()
    start = initial_centroids(frags, x0, f["mass"]) if frags.n else None
    roof = float(design.bench.height) if design.bench.kind == "heading" else None
    t_fly = design.run.flyrock_time
    ho = hand_off(
        frags,
        f["x"],
        spacing,
        ground=ground,
        reference=toe_x,
        direction=1.0,
        start=start,
        roof=roof,
        pile=design.run.pile,
        at_time=None if t_fly is None else float(t_fly) - float(solver.time),
    )
    try:
        from rockblast.report import save_flight
    except ImportError:  # pragma: no cover - report package absent
        pass
    else:
        save_flight(
            folder, ho, frags, ground=ground, t_handoff=solver.time, roof=roof, in_situ=unbroken
        )
    out = ho.summary()
    out["fragments"]["count"] = int(frags.n)
    out["fragmentation"] = _fragmentation(frags, unbroken, spacing, design.dimension)
    if t_fly is not None:
        out["flyrock"]["at_time"]["time_s"] = float(t_fly)
    return out


def _in_situ(design, frags, x0, spacing):
    """In-situ (unbroken) fragments: touching the model's far edges (back, bottom; a
    heading's roof) or larger than OVERSIZE_FRACTION × the bench height (docs/output.md)."""
    from rockblast.analysis.fragments import OVERSIZE_FRACTION, in_situ

    edges = [(0, -1), (1, -1)] + ([(1, 1)] if design.bench.kind == "heading" else [])
    if not frags.n:
        return np.zeros(0, bool)
    oversize = OVERSIZE_FRACTION * float(design.bench.height)
    return in_situ(frags, x0, spacing, edges, oversize=oversize)


def _fragmentation(frags, unbroken, spacing, dim) -> dict:
    """Summary ``fragmentation``: P20/P50/P80 and uniformity of the broken rock (fits above
    two base particle spacings: one-particle fines share one size), and the size of one
    base particle (sizes near it are set by the resolution, not by the blast)."""
    from rockblast.analysis.distribution import broken_rock
    from rockblast.analysis.fragments import EDGE_SPACINGS, OVERSIZE_FRACTION, equivalent_diameter

    base = float(np.max(spacing))

    out = {
        "in_situ_rule": f"fragments within {EDGE_SPACINGS:g} particle spacings of the back or "
        f"bottom edge (a heading's roof) before the blast, or larger than "
        f"{OVERSIZE_FRACTION:g} x the bench height, are in-situ rock",
        "single_particle_m": float(equivalent_diameter(base**dim, dim)),
    }
    if frags.n < 2:
        return out
    return out | broken_rock(frags.size, frags.mass, unbroken, 2.0 * base)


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
    return the summary dict written to ``output/summary.json``.

    ``overrides``: options passed to :func:`rockblast.assembly.build_case` (``loading``,
    ``charge_scaling``, ``h_factor`` …). The SPH phase runs to the hand-off time
    (:func:`rockblast.design.control.handoff_time`: the preset's, else ``run.handoff_time``,
    else the end time), then the fragments fly on to landing. ``end_time`` overrides the
    design's end time (a hand-off after it is cut to it); ``handoff_time`` overrides the
    hand-off.
    """
    from rockblast.assembly import build_case
    from rockblast.design import load_design
    from rockblast.io.hdf5 import StorageOptions
    from rockblast.run import run
    from rockblast.simulation.energy import EnergyRecorder

    t_start = time.perf_counter()
    if isinstance(design, str | Path):
        design = load_design(design)
    d = design if preset is None else design.at_resolution(preset)
    opts = dict(overrides or {})
    opts["loading"] = loading or opts.get("loading") or d.resolution.loading
    case = build_case(design, preset, **opts)
    sim = case.simulation()  # SPH near field with its loads; FEM far field if designed
    solver = sim.system("sph")  # the particles the analysis reads
    # a lone system is run as itself (same steps, and its checkpoint keeps its layout)
    stepped = sim if len(sim.systems) > 1 else solver
    t_end = float(end_time if end_time is not None else d.run.end_time)
    if not t_end > 0.0:
        raise InputError("run.end_time", t_end, "must be a positive time")
    t_sph = sph_end_time(design, preset, end_time, handoff_time)
    x0 = case.state.x[np.argsort(case.state.id, kind="stable")].copy()
    dt0 = stepped.stable_dt()
    interval = d.run.monitor_interval or t_sph / DEFAULT_MONITOR_SAMPLES
    every = max(1, int(round(interval / dt0)))
    monitors = _monitors(case, every)
    folder = RunFolder(
        Path(output),
        command="run",
        inputs={"design": d.to_dict(), "preset": preset, "options": opts},
    )
    out = d.run.output  # [run.output]: fields, precision, compression (docs/output.md)
    energy = EnergyRecorder(stepped)
    res = run(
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
    )
    summary: dict = {
        "case": design.name,
        "preset": preset or "default",
        "particles": int(solver.state.n),
        "steps": int(solver.step_count),
        "end_time_s": max(t_end, float(solver.time)),
        "handoff_time_s": float(solver.time),
        "wall_s": float(res.wall_s),
        "particle_updates_per_s": float(solver.state.n * res.steps_taken / max(res.wall_s, 1e-9)),
        "far_field": _far_field_summary(sim, res),
        "materials": case.describe().get("materials", {}),
        "face": _face_results(design, case, monitors),
        "energy": energy.final(),  # the balance at hand-off (energy.csv: over time)
    }
    summary.update(_fragments_and_flight(design, solver, case, folder.path, x0))
    summary.update(_design_outcomes(d))
    profiles = _face_profiles(d, case, folder.path)
    if profiles is not None:
        summary["face_profiles"] = profiles
    folder.timing("total", time.perf_counter() - t_start)
    folder.write_summary(summary)
    folder.write_manifest({"run": res.summary()})
    if report:
        _report(folder, design, summary)
    return summary


def _design_outcomes(design) -> dict:
    """The design's empirical outcomes for the summary: ``kuz_ram`` (analysis.distribution.
    kuz_ram_of; None for a heading) and ``charge_per_delay_kg`` (the largest charge fired
    within the vibration laws' delay window (empirical.vibration.DELAY_WINDOW_S), for the
    gauges' scaled distance; real hole charges)."""
    from rockblast.analysis.distribution import kuz_ram_of
    from rockblast.design import blast_summary
    from rockblast.empirical.vibration import charge_per_delay

    derived = blast_summary(design)
    return {
        "kuz_ram": kuz_ram_of(design, derived),
        "charge_per_delay_kg": charge_per_delay(derived["charge_mass_kg"], derived["delay_s"]),
    }


def _far_field_summary(sim, res) -> dict:
    """What the far field was: the method, and for FEM its elements and their updates."""
    fem = [s for s in sim.systems if s.name == "fem"]
    if not fem:
        return {"method": "sph"}
    n = int(fem[0].conn.shape[0])
    return {
        "method": "fem",
        "elements": n,
        "ghost_particles": int(sim.couplings[0].ids.size),
        "element_updates_per_s": float(n * res.steps_taken / max(res.wall_s, 1e-9)),
    }


def sph_end_time(design, preset=None, end_time=None, handoff_time=None) -> float:
    """End of the SPH phase: ``handoff_time`` if given (≤ the end time), else the design's
    (:func:`rockblast.design.control.handoff_time`, counted from the last firing time)."""
    from rockblast.design.control import handoff_time as design_handoff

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
    try:
        from rockblast.report import write_report
    except ImportError:  # pragma: no cover - report package absent
        return
    write_report(folder.path, summary, design=design)
