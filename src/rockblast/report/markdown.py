"""``report.md`` of a run folder: run facts, the face-response comparison with the test and
the published model, fragments/throw/flyrock, the figures and plain notes on which
accuracy targets were met and by how much they were missed.

What it reads: the ``summary`` dict (run_blast's ``summary.json``: ``face``, ``flyrock``,
``throw_m``, ``pile``, ``particles``, ``steps``, ``wall_s``, optional ``name``,
``bench_height_m``, ``resolution``; a face entry may carry ``t_ref_s``, the time its
``*_ms`` times are counted from, default 0), and from the folder ``monitors.csv``,
``snapshots.h5`` and ``flight.h5`` (:mod:`rockblast.report.data`) where present. A figure
whose data are missing is left out and the report says so.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rockblast.analysis.face import compare, fit_velocity_height
from rockblast.report import figures as fg
from rockblast.report.data import load_flight, pile_from, read_clusters
from rockblast.report.energy_plot import plot_energy_file
from rockblast.report.fragmentation import _fmt, distribution_figure, fragmentation_lines
from rockblast.report.gauges import report_section as _gauges
from rockblast.report.references import FaceReference, references_for

FIGURES = (
    "velocity_height",
    "response_burden",
    "velocity_history",
    "face_profiles",
    "maps",
    "maps_section",
    "distribution",
    "trajectories",
    "landing_plan",
    "pile",
    "energy",
    "animation",
    "gauges",
    "ppv",
)
#: A rockblast face cluster matches a reference row when their heights differ by less (m).
HEIGHT_TOL = 0.05


def _num(x) -> float:
    return float("nan") if x is None else float(x)


def _face(summary) -> dict[str, np.ndarray]:
    rows = summary.get("face") or []
    keys = (
        "height_m",
        "burden_m",
        "velocity_m_s",
        "response_time_ms",
        "first_motion_ms",
        "end_velocity_m_s",
        "end_time_ms",
        "fit_speed_m_s",
        "fit_angle_deg",
    )
    out = {k: np.array([_num(r.get(k)) for r in rows]) for k in keys}
    out["plateau_found"] = [bool(r.get("plateau_found", True)) for r in rows]
    out["name"] = [str(r.get("name", i + 1)) for i, r in enumerate(rows)]
    out["t_ref_s"] = np.array([_num(r.get("t_ref_s", 0.0)) for r in rows])
    return out


def match_rows(face_height, reference: FaceReference, tol=HEIGHT_TOL) -> list[int | None]:
    """For each reference row, the index of the rockblast face entry at its height."""
    out = []
    for h in reference.height_m:
        d = np.abs(np.asarray(face_height, float) - h)
        out.append(int(np.nanargmin(d)) if d.size and np.nanmin(d) < tol else None)
    return out


def _target_note(what, value, target, model=None):
    ref = f" (paper's model {model:.1f} %)" if model is not None else ""
    if not np.isfinite(value):
        return f"- {what}: not available (missing values){ref}."
    ok = value <= target
    verdict = "met" if ok else f"**missed** by {value - target:.1f} percentage points"
    return f"- {what}: {value:.1f} % against the target ≤ {target:g} %: {verdict}{ref}."


def comparison_section(face, reference: FaceReference, bench_height) -> list[str]:
    """Tables of velocity and response time against the test and the paper's model, the
    quadratic fit, and notes on each target."""
    idx = match_rows(face["height_m"], reference)
    rows = [k for k, i in enumerate(idx) if i is not None]
    lines = [f"Reference: {reference.source}.", ""]
    missing = [reference.height_m[k] for k, i in enumerate(idx) if i is None]
    if missing:
        lines += [
            f"No rockblast cluster within {HEIGHT_TOL} m of the reference heights "
            f"{', '.join(f'{h:g} m' for h in missing)}: left out of the comparison.",
            "",
        ]
    if not rows:
        return lines
    labels = [
        f"{reference.labels[k] if reference.labels else k + 1} ({reference.height_m[k]:g} m)"
        for k in rows
    ]
    take = lambda key: np.array([face[key][idx[k]] for k in rows])
    ref = lambda seq: np.array([seq[k] for k in rows], float)
    v, t = take("velocity_m_s"), take("response_time_ms")
    cv = compare(v, ref(reference.velocity_test_m_s), ref(reference.velocity_model_m_s), labels)
    ct = compare(t, ref(reference.response_test_ms), ref(reference.response_model_ms), labels)
    lines += [
        "**Initial face velocity** (m/s); errors against the test, MAPE = mean "
        "absolute percentage error:",
        "",
        cv.to_markdown("v0", "m/s"),
        "",
        "**Response time** (ms, 99 % of the steady velocity):",
        "",
        ct.to_markdown("t99", "ms", digits=1),
        "",
    ]
    tg = reference.targets
    notes = []
    if tg is not None:
        notes.append(
            _target_note(
                "Face velocity MAPE",
                cv.mape_percent,
                tg.velocity_mape_percent,
                cv.model_mape_percent,
            )
        )
        notes.append(
            _target_note(
                "Response time MAPE",
                ct.mape_percent,
                tg.response_mape_percent,
                ct.model_mape_percent,
            )
        )
        lo, hi = tg.response_band_ms
        out = [
            (lab, x)
            for lab, x in zip(labels, t, strict=True)
            if not (np.isfinite(x) and lo <= x <= hi)
        ]
        notes.append(
            f"- Response times within {lo:g}–{hi:g} ms: "
            + (
                "met for every fragment."
                if not out
                else "**missed** for "
                + "; ".join(
                    f"{lab}: {_fmt(x, '.1f', ' ms')}"
                    + (
                        f" ({x - hi:+.1f} ms beyond)"
                        if np.isfinite(x) and x > hi
                        else f" ({x - lo:+.1f} ms below)"
                        if np.isfinite(x)
                        else ""
                    )
                    for lab, x in out
                )
                + "."
            )
        )
    ok = np.isfinite(face["velocity_m_s"]) & np.isfinite(face["height_m"])
    if np.count_nonzero(ok) >= 3 and bench_height:
        fit = fit_velocity_height(face["height_m"][ok], face["velocity_m_s"][ok], bench_height)
        # The measured profile bulges with its largest velocity inside the face: a fit
        # whose peak lies beyond the bench (η > 1 or < 0) is monotonic over the face.
        inside = fit.convex and 0.0 < fit.eta_peak < 1.0
        shape = (
            f"convex with its peak inside the face (η = {fit.eta_peak:.2f})"
            if inside
            else f"curved, but largest beyond the face (η = {fit.eta_peak:.2f})"
            if fit.convex
            else "not convex"
        )
        want = tg is not None and tg.convex
        notes.append(
            f"- Velocity versus height, v = {fg.quadratic_text(fit)} "
            f"(R² {fit.r2:.2f}): {shape}"
            + (
                "; target met."
                if want and inside
                else "; **target missed** (the test peaks inside the face)."
                if want
                else "."
            )
        )
    if tg is not None and tg.source:
        notes.append(f"- Targets from {tg.source}.")
    return lines + ["Notes:", "", *notes, ""]


def _face_table(face) -> list[str]:
    """The face clusters; v0 is the steady (plateau) velocity, and where no plateau was
    found it is only the flattest window's mean: marked, with the speed at the end of the
    record beside it; the track fitted as the video was (analysis.face_fit) beside both."""
    lines = [
        "| cluster | height m | burden m | v0 m/s | plateau | v at end m/s | track fit m/s "
        "(angle °) | 99 % time ms | first motion ms |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for k, name in enumerate(face["name"]):
        found = face["plateau_found"][k]
        lines.append(
            f"| {name} | {_fmt(face['height_m'][k])} | {_fmt(face['burden_m'][k])} | "
            f"{_fmt(face['velocity_m_s'][k])}{'' if found else ' ⚠'} | "
            f"{'yes' if found else '**no**'} | {_fmt(face['end_velocity_m_s'][k])} | "
            f"{_fit(face, k)} | {_fmt(face['response_time_ms'][k], '.1f')} | "
            f"{_fmt(face['first_motion_ms'][k], '.1f')} |"
        )
    lines.append("")
    flat = [n for n, f in zip(face["name"], face["plateau_found"], strict=True) if not f]
    if flat:
        end = np.nanmax(face["end_time_ms"]) if np.isfinite(face["end_time_ms"]).any() else None
        lines += [
            f"⚠ No steady plateau in the record of {', '.join(flat)}: their v0 is the mean "
            "of the flattest window, not a steady velocity (the face was still accelerating "
            "or slowing); the speed at the end of the record"
            + (f" ({end:.1f} ms)" if end is not None else "")
            + " is given beside it, and their 99 % times refer to that window.",
            "",
        ]
    return lines


def _fit(face, k) -> str:
    """Launch speed and angle of the cluster's track fitted as the video was; "–" when none."""
    v, a = face["fit_speed_m_s"][k], face["fit_angle_deg"][k]
    return "–" if not np.isfinite(v) else f"{v:.2f} ({a:+.1f})"


def _resolution(summary, design):
    """(text, base spacing m) of the run's resolution: ``summary["resolution"]`` if given,
    else the design's preset ``summary["preset"]`` (the base resolution for "default")."""
    res = summary.get("resolution")
    if isinstance(res, dict):
        return ", ".join(f"{k} {v}" for k, v in res.items()), float(res.get("spacing_m", 0))
    if design is None:
        return res, 0.0
    try:
        r = design.resolution.preset(summary.get("preset") or "default")
    except ValueError:  # an unknown preset name: report the base resolution
        r = design.resolution
    text = f"spacing {r.spacing * 1e3:g} mm" + (
        f", {r.refinement.spacing * 1e3:g} mm near charges" if r.refinement else ""
    )
    return text, float(r.spacing)


def _run_facts(summary, design) -> list[str]:
    wall = summary.get("wall_s")
    rows = [
        ("particles", summary.get("particles")),
        ("steps", summary.get("steps")),
        ("wall time", None if wall is None else f"{wall:.1f} s ({wall / 60:.1f} min)"),
        ("resolution", _resolution(summary, design)[0]),
        ("preset", summary.get("preset")),
        ("SPH phase (hand-off to ballistic flight)", _ms(summary.get("handoff_time_s"))),
        ("end time", _ms(summary.get("end_time_s"))),
    ]
    return ["| run | |", "|---|---|"] + [f"| {k} | {v} |" for k, v in rows if v is not None] + [""]


def _ms(t) -> str | None:
    return None if t is None else f"{float(t) * 1e3:.1f} ms"


def _ballistics(summary, design=None) -> list[str]:
    fr, pile = summary.get("flyrock") or {}, summary.get("pile") or {}
    frag = summary.get("fragments") or {}
    far = (fr.get("farthest") or [{}])[0]
    rows = [
        ("throw (centre of mass, horizontal)", summary.get("throw_m"), "m"),
        ("largest flyrock distance", fr.get("max_distance_m"), "m"),
        ("largest launch speed", fr.get("max_speed_m_s"), "m/s"),
        ("farthest fragment: mass", far.get("mass_kg"), "kg"),
        ("farthest fragment: launch speed", far.get("launch_speed_m_s"), "m/s"),
        (
            "fragments flown / landed",
            None if frag.get("flown") is None else f"{frag['flown']} / {frag.get('landed', '–')}",
            "",
        ),
        ("mass flown", frag.get("mass_flown"), "kg"),
        ("longest time of flight", fr.get("max_time_of_flight_s"), "s"),
        (
            f"hazard distance (× safety factor {fr.get('safety_factor', '–')})",
            fr.get("hazard_distance_m"),
            "m",
        ),
        ("pile range", pile.get("range_m"), "m"),
        ("pile slope angle", pile.get("slope_deg"), "°"),
        ("pile height", pile.get("max_height_m"), "m"),
    ]
    rows = [(k, v, u) for k, v, u in rows if v is not None]
    if not rows:
        return []
    return (
        ["| quantity | value |", "|---|---|"]
        + [
            f"| {k} | {v if isinstance(v, str) else _fmt(float(v), '.2f', ' ' + u)} |"
            for k, v, u in rows
        ]
        + [""]
        + (
            ["Masses are per metre of section thickness (2D plane strain).", ""]
            if design is not None and design.dimension == 2
            else []
        )
    )


def _map_snapshots(folder, times):
    from rockblast.io.hdf5 import list_snapshots, read_snapshot

    h5 = Path(folder) / "snapshots.h5"
    if not h5.is_file():
        return []
    infos = list_snapshots(h5)
    if not infos:
        return []
    t = np.array([i.time for i in infos])
    if not times:
        times = (t[len(t) // 2], t[-1])
    pick = sorted({int(np.argmin(np.abs(t - x))) for x in times})
    return [read_snapshot(h5, infos[i].index) for i in pick]


def write_report(
    folder,
    summary: dict,
    references=None,
    figures=FIGURES,
    *,
    design=None,
    kuz_ram=None,
    cluster=None,
    map_times=None,
    site=None,
) -> Path:
    """Write ``report.md`` (and its PNG figures, the GIF) into the run ``folder``.

    ``references``: a :class:`FaceReference`; None looks it up by the case name
    (``summary["name"]`` or ``design.name``). ``figures``: names from :data:`FIGURES`.
    ``kuz_ram``: {"x50", "n"[, "xmax"]} (m) for the size-distribution plot (default
    ``summary["kuz_ram"]``). ``cluster``: the face cluster whose history is drawn
    (default: the middle one). ``map_times`` (s): times of the velocity and damage maps
    (default: the reference's, e.g. 30 and 60 ms for El Aljibe; else mid-run and end).
    ``site``: the site's vibration law {"k" (mm/s), "beta"[, "alpha"]} drawn beside the
    gauges' PPV fit (report.gauges.plot_ppv)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    name = (
        summary.get("name") or summary.get("case") or (design.name if design is not None else "run")
    )
    ref = references if references is not None else references_for(name)
    bench_h = summary.get("bench_height_m") or (
        design.bench.height if design is not None else ref.bench_height_m if ref else None
    )
    face, made, missing = _face(summary), [], []
    want = set(figures)
    tag = f"{name}, preset {summary.get('preset') or 'default'}"

    def figure(key, title, make, name=None):
        if key not in want:
            return
        name = name or f"{key}.png"
        try:
            ok = make(folder / name)
        except (ValueError, KeyError, OSError) as exc:  # data present but unusable
            ok = f"could not be drawn ({exc})"
        if ok is False or isinstance(ok, str):
            missing.append(f"{title}: {ok if isinstance(ok, str) else 'no data in this run'}")
        else:
            made.append(f"![{title}]({name})")

    lines = [f"# rockblast report: {name}", ""]
    if design is not None and design.description:
        lines += [design.description, ""]
    lines += ["## Run", "", *_run_facts(summary, design), "## Face response", ""]
    lines += _face_table(face) if face["name"] else ["No face clusters in this run.", ""]
    if ref is not None and face["name"]:
        lines += ["### Comparison with the test and the published model", ""]
        lines += comparison_section(face, ref, bench_h)
    elif face["name"]:
        lines += ["No published reference for this case: the face results stand alone.", ""]
    has = np.isfinite(face["velocity_m_s"]) if face["name"] else np.zeros(0, bool)
    figure(
        "velocity_height",
        "Face velocity versus normalised height",
        lambda p: (
            bool(has.any() and bench_h)
            and fg.plot_velocity_height(
                face["height_m"][has],
                face["velocity_m_s"][has],
                bench_h,
                p,
                ref,
                title=f"Face velocity versus height ({tag})",
            )
            is not None
        ),
    )
    figure(
        "response_burden",
        "Response time versus burden",
        lambda p: (
            bool(has.any())
            and fg.plot_response_burden(
                face["burden_m"],
                face["response_time_ms"],
                p,
                ref,
                face["first_motion_ms"],
                title=f"Response time versus burden ({tag})",
            )
            is not None
        ),
    )
    figure(
        "velocity_history",
        "Velocity history of one face cluster",
        lambda p: _history(folder, face, cluster, p, tag),
    )
    figure(
        "face_profiles",
        "Face profiles over time",
        lambda p: _face_profiles(summary, bench_h, p, tag),
    )
    lines += made + [""]
    made.clear()
    lines += ["## Fields, fragments, throw and flyrock", "", *_ballistics(summary, design)]
    lines += fragmentation_lines(summary)
    flight = load_flight(folder)
    times_of_maps = map_times if map_times is not None else ref.map_times_s if ref else ()
    three_d = design is not None and design.dimension == 3
    figure(
        "maps",
        "Velocity magnitude and damage maps" + (" (all particles, on x-y)" if three_d else ""),
        lambda p: _maps(folder, times_of_maps, p, tag),
    )
    figure(
        "distribution",
        "Fragment size distribution",
        lambda p: distribution_figure(
            flight, kuz_ram or summary.get("kuz_ram"), _resolution(summary, design)[1], p, tag
        ),
    )
    if three_d and design.holes:
        z_hole = float(design.holes[0].collar[2])
        figure(
            "maps_section",
            f"Velocity magnitude and damage in the section z = {z_hole:g} m (the first hole's)",
            lambda p: _maps(folder, times_of_maps, p, tag, z_section=z_hole),
        )
    figure("trajectories", "Flyrock trajectories", lambda p: _trajectories(flight, p, tag, design))
    if flight is not None and "end_z" in flight:  # a 3D run
        figure("landing_plan", "Landing points in plan", lambda p: _plan(flight, p, tag, design))
    figure("pile", "Muck-pile profile", lambda p: _pile(summary, folder, flight, p, tag))
    energy_title = f"{name} ({summary.get('preset') or 'default'})"
    figure(
        "energy", "Energy balance over time", lambda p: plot_energy_file(folder, p, energy_title)
    )
    figure(
        "animation",
        "Animation of the blast",
        lambda p: _animation(folder, flight, p, tag),
        "blast.gif",
    )
    lines += made + [""]
    made.clear()
    lines += _gauges(folder, summary, design, want, figure, site, tag)
    lines += made + [""]
    if missing:
        lines += ["Figures left out:", "", *[f"- {m}" for m in missing], ""]
    path = folder / "report.md"
    path.write_text("\n".join(lines).rstrip() + "\n")
    return path


def _animation(folder, flight, path, tag=""):
    from rockblast.report.animation import animate

    if not (folder / "snapshots.h5").is_file():
        return False
    animate(folder / "snapshots.h5", path, flight=flight, title=tag)
    return True


def _face_profiles(summary, bench_height, path, tag=""):
    from rockblast.report.profiles import plot_face_profiles

    prof = summary.get("face_profiles")
    if not prof or not prof.get("time_ms"):
        return False
    front = np.array([[np.nan if v is None else v for v in row] for row in prof["front_m"]])
    plot_face_profiles(
        {
            "time_s": np.asarray(prof["time_ms"]) / 1e3,
            "height_m": np.asarray(prof["height_m"]),
            "front_m": front,
        },
        path,
        bench_height=bench_height,
        title=f"Face profiles over time ({tag})",
    )
    return True


def _maps(folder, times, path, tag="", z_section=None):
    snaps = _map_snapshots(folder, times)
    if not snaps:
        return False
    if z_section is not None:
        tag = f"{tag}, section z = {z_section:g} m" if tag else f"section z = {z_section:g} m"
    fg.plot_maps(snaps, path, title=tag, z_section=z_section)
    return True


def _plan(flight, path, tag="", design=None):
    width = None if design is None or design.bench.width is None else float(design.bench.width)
    toe = (
        float(design.bench.face[0][0])
        if design is not None and hasattr(design.bench, "face")
        else 0.0
    )
    return fg.plot_landing_plan(
        flight["end"],
        flight["end_z"],
        flight["mass"],
        flight["landed"],
        reference=toe,
        width=width,
        path=path,
        title=f"Landing points in plan, {tag}",
    )


def _trajectories(flight, path, tag="", design=None):
    if flight is None or len(flight.get("start", [])) == 0:
        return False
    n = len(flight["time_of_flight"])
    shown = min(int(np.count_nonzero(flight["landed"])), 150)
    fg.plot_trajectories(
        flight.get("start_3d", flight["start"]),
        flight.get("velocity_3d", flight["velocity"]),
        flight["k"],
        flight["time_of_flight"],
        path,
        flight["landed"],
        flight.get("ground"),
        end=flight["end"],
        roof=flight.get("roof"),
        title=f"Flyrock trajectories, {tag} ({shown} of {n} flown fragments)",
        bench=None if design is None else design.rock_outline(),
    )
    return True


def _pile(summary, folder, flight, path, tag=""):
    pile = pile_from(summary, folder, flight)
    if pile is None:
        return False
    ground = (
        flight.get("pile_ground")
        if flight is not None and "pile_x" in flight and len(flight["pile_x"]) == len(pile[0])
        else None
    )
    fg.plot_pile(
        *pile, path, ground=ground, slope=summary.get("pile"), title=_pile_title(summary, tag)
    )
    return True


def _pile_title(summary, tag):
    p = summary.get("pile") or {}
    text = [f"slope {p['slope_deg']:.1f}°"] if p.get("slope_deg") is not None else []
    text += [f"range {p['range_m']:.1f} m"] if p.get("range_m") is not None else []
    return f"Muck pile, {tag}" + (f" ({', '.join(text)})" if text else "")


def _history(folder, face, cluster, path, tag=""):
    hist = read_clusters(folder)
    names = [n for n in face["name"] if n in hist]
    if not names:
        return False
    name = cluster if cluster in names else names[len(names) // 2]
    k = face["name"].index(name)
    t0 = face["t_ref_s"][k] if np.isfinite(face["t_ref_s"][k]) else 0.0
    t, v = hist[name]
    fg.plot_velocity_history(
        t,
        v,
        path,
        face["velocity_m_s"][k],
        t0 + 1e-3 * face["first_motion_ms"][k],
        t0 + 1e-3 * face["response_time_ms"][k],
        name,
        plateau_found=face["plateau_found"][k],
        title=f"Velocity history of {name} ({tag})",
    )
    return True
