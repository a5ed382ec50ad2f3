"""What a blast's run is analysed into: the summary's face, fragments, flight, pile,
fragmentation, face profiles and the design's empirical outcomes (the analyse stage of
:mod:`rockblast.blast`)."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from rockblast.analysis import (
    face_profile_history,
    hand_off,
    identify_fragments,
    initial_centroids,
)
from rockblast.analysis.distribution import broken_rock, kuz_ram_of
from rockblast.analysis.face import displacement_onset_time, face_response, face_speed
from rockblast.analysis.face_fit import cluster_drag_factor, fit_cluster_track
from rockblast.analysis.fragments import (
    EDGE_SPACINGS,
    OVERSIZE_FRACTION,
    equivalent_diameter,
    in_situ,
)
from rockblast.assembly.particles import ROCK
from rockblast.design import blast_summary
from rockblast.design.derived import point_burden
from rockblast.empirical.vibration import charge_per_delay
from rockblast.errors import InputError
from rockblast.io.hdf5 import list_snapshots, read_snapshot
from rockblast.simulation.ghosts import GhostTie

try:  # the flight record's file needs the report package
    from rockblast.report import save_flight
except ImportError:  # pragma: no cover - report package absent
    save_flight = None


def face_results(design, case, monitors) -> list[dict]:
    """Steady velocity and response times of every face cluster (Bermejo et al.'s definitions);
    the speed at the end of the record beside them, the only velocity there is when no
    plateau was found (``plateau_found`` false: the steady value is the flattest window's)."""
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
                "displacement_onset_ms": finite_or_none(
                    displacement_onset_time(t, h[:, 2 : 2 + dim]) * 1e3
                ),
                "plateau_found": bool(r.plateau.found),
                "end_velocity_m_s": float(face_speed(v)[-1]),
                "end_time_ms": float(t[-1] * 1e3),
                "particles": int(ms.ids.size),
            }
            | video_fit(design, case, mon, t, h[:, 2 : 2 + dim])
        )
    return rows


def video_fit(design, case, mon, t, x) -> dict:
    """The cluster's centre track fitted as the video was (analysis.face_fit: from the
    displacement onset to the end of the record, drag of a sphere of the cluster's size);
    null values where the track is too short or the case is not 2D."""
    out = dict.fromkeys(("fit_speed_m_s", "fit_angle_deg", "fit_start_ms", "fit_rms_m"))
    if design.dimension != 2:
        return out
    rock = [m for m in getattr(case, "materials", ()) if m.name == design.rock.material]
    radius = getattr(mon, "radius", None)
    k = cluster_drag_factor(2 * float(radius), rock[0].density) if rock and radius else 0.0
    try:
        f = fit_cluster_track(t, x, drag=k)
    except InputError:
        return out
    return {
        "fit_speed_m_s": f.speed,
        "fit_angle_deg": f.angle_deg,
        "fit_start_ms": f.t_start * 1e3,
        "fit_rms_m": f.rms_residual,
    }


def finite_or_none(value) -> float | None:
    """JSON has no NaN: a value that never occurred is null."""
    return float(value) if np.isfinite(value) else None


PROFILE_TIMES = 7  # face profiles drawn over the SPH phase (first and last snapshot among them)


def face_profiles(design, case, folder) -> dict | None:
    """Rock face profiles at a few snapshot times, in the summary's units."""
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


def fragments_and_flight(design, solver, case, folder, x0) -> dict:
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
    f = solver.fields()
    order = np.argsort(solver.state.id, kind="stable")
    spacing = solver.state.dx0[order]
    rock = case.role[f["id"]] == ROCK
    frags = identify_fragments(
        f["x"], f["v"], f["mass"], f["rho"], f["damage"], spacing=spacing, mask=rock, ids=f["id"]
    )
    unbroken = unbroken_rock(design, frags, x0, spacing)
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
    if save_flight is not None:
        save_flight(
            folder, ho, frags, ground=ground, t_handoff=solver.time, roof=roof, in_situ=unbroken
        )
    out = ho.summary()
    out["fragments"]["count"] = int(frags.n)
    out["fragmentation"] = fragmentation(frags, unbroken, spacing, design.dimension)
    if t_fly is not None:
        out["flyrock"]["at_time"]["time_s"] = float(t_fly)
    return out


def unbroken_rock(design, frags, x0, spacing):
    """In-situ (unbroken) fragments: touching the model's far edges (back, bottom; a
    heading's roof) or larger than OVERSIZE_FRACTION × the bench height (docs/output.md)."""
    edges = [(0, -1), (1, -1)] + ([(1, 1)] if design.bench.kind == "heading" else [])
    if not frags.n:
        return np.zeros(0, bool)
    oversize = OVERSIZE_FRACTION * float(design.bench.height)
    return in_situ(frags, x0, spacing, edges, oversize=oversize)


def fragmentation(frags, unbroken, spacing, dim) -> dict:
    """Summary ``fragmentation``: P20/P50/P80 and uniformity of the broken rock (fits above
    two base particle spacings: one-particle fines share one size), and the size of one
    base particle (sizes near it are set by the resolution, not by the blast)."""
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


def design_outcomes(design) -> dict:
    """The design's empirical outcomes for the summary: ``kuz_ram`` (analysis.distribution.
    kuz_ram_of; None for a heading) and ``charge_per_delay_kg`` (the largest charge fired
    within the vibration laws' delay window (empirical.vibration.DELAY_WINDOW_S), for the
    gauges' scaled distance; real hole charges)."""
    derived = blast_summary(design)
    return {
        "kuz_ram": kuz_ram_of(design, derived),
        "charge_per_delay_kg": charge_per_delay(derived["charge_mass_kg"], derived["delay_s"]),
    }


def far_field_summary(sim, res) -> dict:
    """What the far field was: the method, and for FEM its elements and their updates."""
    fem = [s for s in sim.systems if s.name == "fem"]
    if not fem:
        return {"method": "sph"}
    n = int(fem[0].conn.shape[0])
    tie = isinstance(sim.couplings[0], GhostTie)
    return {
        "method": "fem",
        "elements": n,
        "coupling": "tie" if tie else "contact",
        "ghost_particles": int(sim.couplings[0].ids.size) if tie else 0,
        "element_updates_per_s": float(n * res.steps_taken / max(res.wall_s, 1e-9)),
    }
