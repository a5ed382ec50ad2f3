"""Calibration: adjust chosen parameters so that a blast reproduces measured face
velocities and response times.

This is curve fitting, labelled as such everywhere it is written: calibrated values are
fitted to one case's measurements and are not a prediction for another blast.

Objective (both quantities weigh equally, as relative errors):

    J = (1/n_v) Σ ((v_i − v̂_i)/v̂_i)² + (1/n_t) Σ ((t_i − t̂_i)/t̂_i)²

over the measured rows (v̂: measured velocity, t̂: measured response time; a quantity left
blank in the CSV is skipped; a value the run did not produce counts as a 100 % error).
Search: the parameters are mapped to the unit cube u = (x − lower)/(upper − lower); a
Latin hypercube of max(2n + 1, 4) points (McKay, Beckman & Conover 1979) picks the start,
then bounded Nelder–Mead (scipy.optimize.minimize; Nelder & Mead 1965) refines it. Every
evaluation is one run_blast call in ``OUTPUT/runs/run_NNN``; the search stops after
``max_runs`` runs in all.
"""

from __future__ import annotations

import csv
import time
from pathlib import Path

import numpy as np
from scipy.optimize import minimize
from scipy.stats import qmc

from rockblast.analysis.face import compare
from rockblast.design import load_design
from rockblast.errors import InputError
from rockblast.io.runfolder import RunFolder
from rockblast.report.markdown import HEIGHT_TOL
from rockblast.study.variants import make_spec, run_variant

NOTE = (
    "Calibration: the parameters below are fitted to this case's measurements; they are "
    "not a prediction for another blast."
)
COLUMNS = ("height_m", "velocity_m_s", "response_time_ms")
PENALTY = 1.0e3  # objective of a run that failed
#: Nelder–Mead stops when the simplex spans less than XATOL of each parameter's range and
#: the objective varies less than FATOL across it (~0.03 % rms relative error).
XATOL, FATOL = 1e-3, 1e-7
ERROR_KEY = {
    "velocity_m_s": "velocity_error_percent",
    "response_time_ms": "response_time_error_percent",
}


class _Budget(Exception):
    """Raised inside the objective when max_runs is spent."""


def read_measurements(path) -> dict[str, np.ndarray]:
    """Columns height_m, velocity_m_s, response_time_ms of a CSV (blank → nan)."""
    path = Path(path)
    try:
        text = path.read_bytes().decode("utf-8-sig").splitlines()  # a BOM is no header
    except OSError as exc:
        raise InputError(str(path), str(path), f"cannot read: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise InputError(str(path), str(path), "not a UTF-8 text (CSV) file") from None
    rows = list(
        csv.DictReader(line for line in text if line.strip() and not line.lstrip().startswith("#"))
    )
    if not rows or "height_m" not in rows[0]:
        raise InputError(
            str(path),
            list(rows[0]) if rows else [],
            f"needs a header with height_m and velocity_m_s and/or "
            f"response_time_ms ({', '.join(COLUMNS)})",
        )
    cols = [c for c in COLUMNS[1:] if c in rows[0]]
    if not cols:
        raise InputError(str(path), list(rows[0]), "no velocity_m_s or response_time_ms column")
    out = {}
    for c in ("height_m", *cols):
        vals = []
        for k, r in enumerate(rows):
            cell = (r.get(c) or "").strip()
            try:
                vals.append(float(cell) if cell else np.nan)
            except ValueError:
                raise InputError(f"{path}:{k + 2}:{c}", cell, "not a number") from None
            if cell and not np.isfinite(vals[-1]):
                raise InputError(f"{path}:{k + 2}:{c}", cell, "must be a finite number")
            if c != "height_m" and cell and not vals[-1] > 0:
                raise InputError(f"{path}:{k + 2}:{c}", cell, "must be positive")
        out[c] = np.array(vals)
    for c in COLUMNS[1:]:
        out.setdefault(c, np.full(len(rows), np.nan))
    if np.any(~np.isfinite(out["height_m"])):
        raise InputError(f"{path}:height_m", None, "every row needs a height")
    return out


def check_heights(design, heights, where="height_m"):
    """Every measured height needs a face cluster monitor of the design within HEIGHT_TOL."""
    have = np.array(
        [
            m.face_height
            for m in design.monitors
            if m.kind == "cluster" and m.face_height is not None
        ],
        float,
    )
    for h in heights:
        if have.size == 0 or np.min(np.abs(have - h)) >= HEIGHT_TOL:
            raise InputError(
                where,
                float(h),
                "no cluster monitor at this face height in the "
                f"design (monitors at {', '.join(f'{x:g}' for x in have)} m)",
            )


def face_values(summary, heights):
    """Simulated (velocity, response time ms) at the measured heights (nan where absent)."""
    face = (summary or {}).get("face") or []
    hs = np.array([float(f.get("height_m", np.nan)) for f in face])
    v, t = np.full(len(heights), np.nan), np.full(len(heights), np.nan)
    for i, h in enumerate(heights):
        if hs.size and np.nanmin(np.abs(hs - h)) < HEIGHT_TOL:
            f = face[int(np.nanargmin(np.abs(hs - h)))]
            v[i] = np.nan if f.get("velocity_m_s") is None else f["velocity_m_s"]
            t[i] = np.nan if f.get("response_time_ms") is None else f["response_time_ms"]
    return v, t


def objective(meas, v, t) -> float:
    """J of the module docstring."""
    j = 0.0
    for sim, key in ((v, "velocity_m_s"), (t, "response_time_ms")):
        ref = meas[key]
        use = np.isfinite(ref)
        if use.any():
            e = np.where(np.isfinite(sim[use]), (sim[use] - ref[use]) / ref[use], 1.0)
            j += float(np.mean(e**2))
    return j


def _bounds(design_path, parameters, preset):
    """SI (lower, upper) of each parameter, each end validated on the design."""
    out = []
    for name, lo, hi in parameters:
        a = make_spec(design_path, [(name, lo)], preset=preset, output="-")["values_si"][0]
        b = make_spec(design_path, [(name, hi)], preset=preset, output="-")["values_si"][0]
        if not (isinstance(a, float | int) and isinstance(b, float | int)):
            raise InputError(name, (lo, hi), "calibration needs a numeric parameter")
        if not a < b:
            raise InputError(name, (lo, hi), "the lower bound must be below the upper bound")
        out.append((float(a), float(b)))
    for k in (0, 1):  # every parameter at once, at each end
        make_spec(
            design_path,
            [(p[0], b[k]) for p, b in zip(parameters, out, strict=True)],
            preset=preset,
            output="-",
        )
    return np.array(out)


def calibrate(
    design_path,
    measurements_csv,
    parameters,
    *,
    preset=None,
    output,
    max_runs=30,
    seed=0,
    runner=None,
) -> dict:
    """Fit ``parameters`` = [(name, lower, upper), ...] (names as in
    :mod:`rockblast.study.variants`; bounds in SI or with units) to the measurements.
    Writes ``calibration.json`` and ``calibration.md`` in ``output``; returns the JSON.
    ``runner``: what runs one blast (default :func:`rockblast.blast.run_blast`)."""
    meas = read_measurements(measurements_csv)
    design = load_design(design_path, preset)
    check_heights(design, meas["height_m"], f"{measurements_csv}:height_m")
    if not parameters:
        raise InputError("parameters", parameters, "give at least one parameter to fit")
    if int(max_runs) < 2:
        raise InputError("max_runs", max_runs, "need at least 2 runs")
    names = [p[0] for p in parameters]
    box = _bounds(design_path, parameters, preset)
    runs: list[dict] = []
    cache: dict[tuple, float] = {}
    t_start = time.perf_counter()

    def evaluate(u):
        u = np.clip(np.asarray(u, float), 0.0, 1.0)
        key = tuple(np.round(u, 9))
        if key in cache:
            return cache[key]
        if len(runs) >= max_runs:
            raise _Budget
        x = box[:, 0] + u * (box[:, 1] - box[:, 0])
        spec = make_spec(
            design_path,
            list(zip(names, map(float, x), strict=True)),
            preset=preset,
            output=Path(output) / "runs" / f"run_{len(runs):03d}",
            label=f"run_{len(runs):03d}",
        )
        res = run_variant(spec, runner)
        v, t = face_values(res["summary"], meas["height_m"])
        j = objective(meas, v, t) if res["status"] == "ok" else PENALTY
        runs.append(
            {
                "run": len(runs),
                "folder": res["output"],
                "status": res["status"],
                "comparable": res["status"] == "ok" and comparable(meas, v, t),
                "parameters": dict(zip(names, map(float, x), strict=True)),
                "objective": j,
                "velocity_m_s": v,
                "response_time_ms": t,
                **({"error": res["error"]} if res["status"] != "ok" else {}),
            }
        )
        cache[key] = j
        return j

    n = len(names)
    n0 = min(int(max_runs), max(2 * n + 1, 4))
    start = qmc.LatinHypercube(d=n, seed=seed).random(n0)
    try:
        for u in start:
            evaluate(u)
        best = start[int(np.argmin([r["objective"] for r in runs]))]
        simplex = np.vstack(
            [best]
            + [np.where(best + 0.15 * e <= 1, best + 0.15 * e, best - 0.15 * e) for e in np.eye(n)]
        )
        minimize(
            evaluate,
            best,
            method="Nelder-Mead",
            bounds=[(0.0, 1.0)] * n,
            options={
                "initial_simplex": simplex,
                "maxfev": int(max_runs),
                "xatol": XATOL,
                "fatol": FATOL,
            },
        )
    except _Budget:
        pass
    result = _result(
        design_path,
        measurements_csv,
        meas,
        names,
        box,
        runs,
        preset,
        max_runs,
        time.perf_counter() - t_start,
    )
    folder = RunFolder(
        output,
        command="calibrate",
        inputs={
            "design": str(design_path),
            "measurements": str(measurements_csv),
            "parameters": [[str(v) for v in p] for p in parameters],
            "preset": preset,
            "max_runs": int(max_runs),
        },
    )
    folder.write_json("calibration.json", result)
    folder.file("calibration.md").write_text(calibration_markdown(result))
    folder.write_manifest()
    return result


def comparable(meas, v, t) -> bool:
    """Whether a run produced at least one value at a measured row (else its objective
    only counts missing values, and says nothing about the parameters)."""
    return any(
        bool(np.any(np.isfinite(meas[key]) & np.isfinite(sim)))
        for sim, key in ((v, "velocity_m_s"), (t, "response_time_ms"))
    )


def _result(design_path, csv_path, meas, names, box, runs, preset, max_runs, wall):
    ok = [
        r for r in runs if r["status"] == "ok" and r["comparable"] and np.isfinite(r["objective"])
    ]
    if not ok:
        return _no_optimum(design_path, csv_path, names, box, runs, preset, max_runs, wall)
    best = min(ok, key=lambda r: r["objective"])
    h = meas["height_m"]
    errors, mape = [], {}
    for key, sim in (
        ("velocity_m_s", best["velocity_m_s"]),
        ("response_time_ms", best["response_time_ms"]),
    ):
        use = np.isfinite(meas[key])
        if use.any():
            c = compare(sim[use], meas[key][use])
            mape[key] = c.mape_percent
    for i in range(h.size):
        row = {"height_m": float(h[i])}
        for key, sim in (
            ("velocity_m_s", best["velocity_m_s"]),
            ("response_time_ms", best["response_time_ms"]),
        ):
            m = meas[key][i]
            if np.isfinite(m):
                row[f"measured_{key}"] = float(m)
                row[f"calibrated_{key}"] = float(sim[i])
                row[ERROR_KEY[key]] = float(100 * (sim[i] - m) / m)
        errors.append(row)
    return {
        "kind": "calibration",
        "note": NOTE,
        "optimum_found": True,
        "design": str(design_path),
        "measurements": str(csv_path),
        "preset": preset,
        "parameters": [
            {
                "name": nm,
                "lower": float(b[0]),
                "upper": float(b[1]),
                "fitted": best["parameters"][nm],
                "at_bound": bool(
                    np.isclose(best["parameters"][nm], b[0], rtol=1e-6)
                    or np.isclose(best["parameters"][nm], b[1], rtol=1e-6)
                ),
            }
            for nm, b in zip(names, box, strict=True)
        ],
        "objective": best["objective"],
        "best_run": best["folder"],
        "errors": errors,
        "velocity_mape_percent": mape.get("velocity_m_s"),
        "response_time_mape_percent": mape.get("response_time_ms"),
        "runs": len(runs),
        "max_runs": int(max_runs),
        "failed_runs": sum(r["status"] != "ok" for r in runs),
        "wall_s": wall,
        "history": [
            {k: v for k, v in r.items() if k not in ("velocity_m_s", "response_time_ms")}
            for r in runs
        ],
    }


def _history(runs):
    return [
        {k: v for k, v in r.items() if k not in ("velocity_m_s", "response_time_ms")} for r in runs
    ]


def _no_optimum(design_path, csv_path, names, box, runs, preset, max_runs, wall):
    """The result when no run gave a value comparable with the measurements."""
    failed = sum(r["status"] != "ok" for r in runs)
    why = (
        f"no optimum: none of the {len(runs)} runs gave a face velocity or response "
        f"time at the measured heights ({failed} failed)"
    )
    return {
        "kind": "calibration",
        "note": NOTE,
        "optimum_found": False,
        "reason": why,
        "design": str(design_path),
        "measurements": str(csv_path),
        "preset": preset,
        "parameters": [
            {
                "name": nm,
                "lower": float(b[0]),
                "upper": float(b[1]),
                "fitted": None,
                "at_bound": False,
            }
            for nm, b in zip(names, box, strict=True)
        ],
        "objective": None,
        "best_run": None,
        "errors": [],
        "velocity_mape_percent": None,
        "response_time_mape_percent": None,
        "runs": len(runs),
        "max_runs": int(max_runs),
        "failed_runs": failed,
        "wall_s": wall,
        "history": _history(runs),
    }


def calibration_markdown(r: dict) -> str:
    """Short calibration.md."""
    if not r.get("optimum_found", True):
        return "\n".join(
            [
                "# Calibration (fitted to measurements — not a prediction)",
                "",
                r["note"],
                "",
                f"{r['reason']}.",
                "",
            ]
        )
    f = lambda x, s=".3g": "–" if x is None or not np.isfinite(x) else format(x, s)
    lines = [
        "# Calibration (fitted to measurements — not a prediction)",
        "",
        r["note"],
        "",
        f"Design `{r['design']}`, measurements `{r['measurements']}`, "
        f"{r['runs']} runs of {r['max_runs']} allowed ({r['failed_runs']} failed), "
        f"objective J = {f(r['objective'], '.4g')}.",
        "",
        "| parameter | lower | upper | fitted |",
        "|---|---|---|---|",
    ]
    for p in r["parameters"]:
        lines.append(
            f"| {p['name']} | {f(p['lower'])} | {f(p['upper'])} | "
            f"{f(p['fitted'], '.5g')}{' (at a bound)' if p['at_bound'] else ''} |"
        )
    lines += [
        "",
        "Remaining errors of the best run:",
        "",
        "| height m | v measured | v calibrated | error % | t99 measured ms | "
        "t99 calibrated ms | error % |",
        "|---|---|---|---|---|---|---|",
    ]
    for e in r["errors"]:
        lines.append(
            f"| {e['height_m']:g} | {f(e.get('measured_velocity_m_s'), '.2f')} | "
            f"{f(e.get('calibrated_velocity_m_s'), '.2f')} | "
            f"{f(e.get('velocity_error_percent'), '+.1f')} | "
            f"{f(e.get('measured_response_time_ms'), '.1f')} | "
            f"{f(e.get('calibrated_response_time_ms'), '.1f')} | "
            f"{f(e.get('response_time_error_percent'), '+.1f')} |"
        )
    lines += [
        "",
        f"Mean absolute error: velocity {f(r['velocity_mape_percent'], '.1f')} %, "
        f"response time {f(r['response_time_mape_percent'], '.1f')} %.",
        "",
        f"Best run: `{r['best_run']}`.",
        "",
    ]
    return "\n".join(lines)
