"""Parameter sweeps: one blast per value, run as tasks on Dask, tabulated and plotted.

Each variant (see :mod:`rockblast.study.variants` for what a parameter can be) is
validated before any task starts, then run by :func:`rockblast.study.variants.run_variant`
— which calls :func:`rockblast.blast.run_blast` — as one Dask task writing its own run
folder ``OUTPUT/<parameter>=<value>/``. Scheduling: a Dask ``LocalCluster`` of processes
with one thread each (default: as many workers as cores, at most one per variant), or an
existing cluster at ``scheduler`` (its workers must see the output folder and the design's
library files at the same paths, e.g. on a shared file system). The results are collected
into ``OUTPUT/sweep.json`` and plotted in ``OUTPUT/sweep.png``.
"""

from __future__ import annotations

import logging
import os
import re
import time
from pathlib import Path

import numpy as np

from rockblast.errors import InputError
from rockblast.io.runfolder import RunFolder
from rockblast.study.variants import DELAY, ENERGY, TENSILE, make_spec, run_variant
from rockblast.units import UNITS

#: SI symbol of each dimension, for the table's ``unit``.
SI_UNITS = {
    "length": "m",
    "time": "s",
    "pressure": "Pa",
    "density": "kg/m3",
    "velocity": "m/s",
    "angle": "deg",
    "mass": "kg",
    "energy": "J",
    "specific_energy": "J/kg",
    "linear_density": "kg/m",
    "rate": "1/s",
}
COLUMNS = (
    "throw_m",
    "flyrock_max_distance_m",
    "flyrock_max_speed_m_s",
    "pile_slope_deg",
    "pile_range_m",
    "pile_max_height_m",
    "face_velocity_mean_m_s",
    "handoff_time_s",
    "wall_s",
)
# a bonded-particle section (summary "model": "bonded_dem"): its books and fragments
SECTION_COLUMNS = (
    "bonds_broken_tension",
    "bonds_broken_shear",
    "fragments_count",
    "largest_fragment_m2",
    "largest_fragment_share",
    "fragment_a50_m2",
    "expansion_work_J",
    "kinetic_J",
    "bond_strain_J",
    "contact_strain_J",
    "friction_J",
    "boundary_J",
    "energy_relative_error",
)


def variant_label(parameter: str, value) -> str:
    """Folder name ``<parameter>=<value>``: spaces dropped, ``*`` spelled ``all``."""
    text = f"{parameter}={value}".replace("*", "all")
    return re.sub(r"[^\w.=+\-\[\]]", "", re.sub(r"\s+", "", text))


def unit_of(parameter: str, values) -> str:
    """SI unit of the swept values ("" for factors, names and plain numbers)."""
    if parameter == DELAY:
        return "s"
    if parameter in (ENERGY, TENSILE):
        return ""
    for v in values:
        m = re.match(r"^\s*[-+]?[\d.]+(?:[eE][-+]?\d+)?\s*(\S.*?)\s*$", str(v))
        if m and m.group(1) in UNITS:
            return SI_UNITS.get(UNITS[m.group(1)][1], "")
    return ""


def sweep_specs(design_path, parameter, values, *, preset=None, output, overrides=None):
    """Validated task specs, one per value; raises before anything is written."""
    values = list(values)
    if not values:
        raise InputError(parameter, values, "give at least one value to sweep")
    specs, seen = [], set()
    for v in values:
        label = variant_label(parameter, v)
        if label in seen:
            raise InputError(parameter, v, "value given twice")
        seen.add(label)
        specs.append(
            make_spec(
                design_path,
                [(parameter, v)],
                preset=preset,
                label=label,
                output=Path(output) / label,
                overrides=overrides,
            )
        )
    return specs


def _get(summary, *keys):
    node = summary
    for k in keys:
        if not isinstance(node, dict) or node.get(k) is None:
            return None
        node = node[k]
    return float(node) if isinstance(node, int | float) else None


def sweep_row(result: dict, value_text) -> dict:
    """One row of ``sweep.json`` from a task result."""
    s = result.get("summary") or {}
    v = [_get(f, "velocity_m_s") for f in s.get("face") or []]
    v = [x for x in v if x is not None and np.isfinite(x)]
    si = result["values_si"][0]
    row = {
        "label": result["label"],
        "value": si,
        "value_text": str(value_text),
        "status": result["status"],
        "folder": result["output"],
        "throw_m": _get(s, "throw_m"),
        "flyrock_max_distance_m": _get(s, "flyrock", "max_distance_m"),
        "flyrock_max_speed_m_s": _get(s, "flyrock", "max_speed_m_s"),
        "pile_slope_deg": _get(s, "pile", "slope_deg"),
        "pile_range_m": _get(s, "pile", "range_m"),
        "pile_max_height_m": _get(s, "pile", "max_height_m"),
        "face_velocity_mean_m_s": float(np.mean(v)) if v else None,
        "handoff_time_s": _get(s, "handoff_time_s"),
        "wall_s": _get(s, "wall_s"),
    }
    if s.get("model") == "bonded_dem":
        row.update(section_row(s))
    if result["status"] != "ok":
        row["error"] = result.get("error")
    return row


def section_row(s: dict) -> dict:
    """The :data:`SECTION_COLUMNS` of a section run's summary (energies at its end)."""
    e = s.get("energy") or {}
    return {
        "bonds_broken_tension": _get(s, "bonds", "broken_tension"),
        "bonds_broken_shear": _get(s, "bonds", "broken_shear"),
        "fragments_count": _get(s, "fragments", "count"),
        "largest_fragment_m2": _get(s, "fragments", "largest_area_m2"),
        "largest_fragment_share": _get(s, "fragments", "largest_share"),
        "fragment_a50_m2": _get(s, "fragments", "gradation", "a50_m2"),
        "expansion_work_J": _get(e, "expansion_J"),
        "kinetic_J": _get(e, "kinetic_J"),
        "bond_strain_J": _get(e, "bond_strain_J"),
        "contact_strain_J": _get(e, "contact_strain_J"),
        "friction_J": _get(e, "friction_J"),
        "boundary_J": _get(e, "boundary_J"),
        "energy_relative_error": _get(e, "relative_error"),
    }


def _client(scheduler, n_workers, n_tasks):
    """(client, closer): an existing cluster's client, or a LocalCluster of processes with
    one thread each; Numba threads per worker = cores / workers (no oversubscription)."""
    from dask.distributed import Client, LocalCluster

    if scheduler:
        client = Client(scheduler)
        return client, client.close
    cores = os.cpu_count() or 1
    n = int(n_workers) if n_workers else max(1, min(cores, n_tasks))
    threads = str(max(1, cores // n))
    cluster = LocalCluster(
        n_workers=n,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=logging.WARNING,
        env={"NUMBA_NUM_THREADS": threads, "OMP_NUM_THREADS": threads},
    )
    client = Client(cluster)

    def close():
        client.close()
        cluster.close()

    return client, close


def run_tasks(specs, *, scheduler=None, n_workers=None, client=None, runner=None) -> list[dict]:
    """Run the specs on Dask (``client`` given, ``scheduler`` address, or a LocalCluster);
    results in the order of the specs. ``runner``: what runs one blast (default
    :func:`rockblast.blast.run_blast`; it travels to the workers, so it must pickle)."""
    close = None
    if client is None:
        client, close = _client(scheduler, n_workers, len(specs))
    try:
        futures = [
            client.submit(
                run_variant,
                s,
                runner,
                key=f"rockblast-{s['label']}-{i}-{time.time_ns()}",
                pure=False,
            )
            for i, s in enumerate(specs)
        ]
        return client.gather(futures)
    finally:
        if close is not None:
            close()


def sweep(
    design_path,
    parameter,
    values,
    *,
    preset=None,
    output,
    scheduler=None,
    n_workers=None,
    client=None,
    overrides=None,
    runner=None,
) -> dict:
    """Run ``design_path`` once per value of ``parameter``; returns the ``sweep.json``
    contents: ``sweep`` (what was swept) and ``rows`` (one per variant, in value order).
    ``runner``: what runs one blast (:func:`run_tasks`)."""
    values = list(values)
    specs = sweep_specs(
        design_path, parameter, values, preset=preset, output=output, overrides=overrides
    )
    t0 = time.perf_counter()
    results = run_tasks(
        specs, scheduler=scheduler, n_workers=n_workers, client=client, runner=runner
    )
    rows = [sweep_row(r, v) for r, v in zip(results, values, strict=True)]
    table = {
        "sweep": {
            "design": str(design_path),
            "parameter": parameter,
            "unit": unit_of(parameter, values),
            "preset": preset,
            "scheduler": scheduler or ("client" if client else "LocalCluster"),
            "variants": len(rows),
            "failed": sum(r["status"] != "ok" for r in rows),
            "wall_s": time.perf_counter() - t0,
        },
        "rows": rows,
    }
    folder = RunFolder(
        output,
        command="sweep",
        inputs={
            "design": str(design_path),
            "parameter": parameter,
            "values": [str(v) for v in values],
            "preset": preset,
        },
    )
    folder.write_json("sweep.json", table)
    if rows and all("largest_fragment_m2" in r for r in rows if r["status"] == "ok"):
        plot_section_sweep(table, _gradations(results), folder.file("sweep.png"))
    else:
        plot_sweep(table, _profiles(results), folder.file("sweep.png"))
    folder.write_manifest()
    return table


def _profiles(results):
    from rockblast.report.data import pile_from

    return [
        pile_from(r.get("summary") or {}, r["output"]) if r["status"] == "ok" else None
        for r in results
    ]


def _gradations(results):
    """Each section variant's fragment gradation (area sizes, passing shares) or None."""
    out = []
    for r in results:
        g = ((r.get("summary") or {}).get("fragments") or {}).get("gradation") or {}
        ok = r["status"] == "ok" and g.get("area_m2")
        out.append((np.asarray(g["area_m2"]), np.asarray(g["passing"])) if ok else None)
    return out


def _axis_values(table):
    info, rows = table["sweep"], table["rows"]
    numeric = all(isinstance(r["value"], int | float) for r in rows)
    scale, unit_txt = (1e3, "ms") if info["unit"] == "s" else (1.0, info["unit"])
    x = np.array([r["value"] * scale for r in rows]) if numeric else np.arange(len(rows))
    return x, numeric, info["parameter"] + (f" ({unit_txt})" if unit_txt else "")


def plot_section_sweep(table: dict, gradations, path):
    """A bonded-section sweep: bonds broken (tension, shear), the largest fragment's share
    of the rock, the energy books at the end and the fragment gradations per variant."""
    from rockblast.report.figures import new_figure

    rows = table["rows"]
    x, numeric, label = _axis_values(table)
    col = lambda key: np.array([np.nan if r.get(key) is None else r[key] for r in rows], float)
    fig, axes = new_figure((15.0, 3.8), 1, 4)
    a = axes[0, 0]
    a.plot(x, col("bonds_broken_tension"), "o-", label="tension")
    a.plot(x, col("bonds_broken_shear"), "s--", label="shear")
    a.set_ylabel("bonds broken")
    a.legend(fontsize=7)
    axes[0, 1].plot(x, 100 * col("largest_fragment_share"), "o-", color="C2")
    axes[0, 1].set_ylabel("largest fragment (% of the area)")
    a = axes[0, 2]
    for key, name in (("expansion_work_J", "expansion work"), ("boundary_J", "boundary"),
                      ("friction_J", "friction"), ("kinetic_J", "kinetic"),
                      ("bond_strain_J", "bond strain")):  # fmt: skip
        a.plot(x, col(key) / 1e3, "o-", label=name)
    a.set_ylabel("energy at the end (kJ per m)")
    a.legend(fontsize=7)
    for a in axes[0, :3]:
        a.set_xlabel(label)
        a.grid(alpha=0.3)
        if not numeric:
            a.set_xticks(x, [r["value_text"] for r in rows], rotation=30, fontsize=7)
    a = axes[0, 3]
    for r, g in zip(rows, gradations, strict=True):
        if g is not None:
            a.semilogx(g[0], 100 * g[1], label=r["value_text"])
    a.set_xlabel("fragment area (m²)")
    a.set_ylabel("passing (% of the area)")
    a.grid(alpha=0.3)
    if any(g is not None for g in gradations):
        a.legend(fontsize=7, title=table["sweep"]["parameter"], title_fontsize=7)
    fig.suptitle(f"Sweep of {table['sweep']['parameter']}: {Path(table['sweep']['design']).name}",
                 fontsize=10)  # fmt: skip
    fig.savefig(path, dpi=120)
    return fig


def plot_sweep(table: dict, profiles, path):
    """Throw (and flyrock distance), pile slope angle and pile profiles against the swept
    value (ms for a delay; categorical for names)."""
    from rockblast.report.figures import new_figure

    info, rows = table["sweep"], table["rows"]
    x, numeric, label = _axis_values(table)
    fig, axes = new_figure((13.0, 3.8), 1, 3)
    col = lambda key: np.array([np.nan if r[key] is None else r[key] for r in rows], float)
    a = axes[0, 0]
    a.plot(x, col("throw_m"), "o-", label="throw (centre of mass)")
    a.plot(x, col("flyrock_max_distance_m"), "s--", label="largest flyrock distance")
    a.set_ylabel("distance (m)")
    a.legend(fontsize=7)
    axes[0, 1].plot(x, col("pile_slope_deg"), "o-", color="C2")
    axes[0, 1].set_ylabel("pile slope angle (°)")
    for a in axes[0, :2]:
        a.set_xlabel(label)
        a.grid(alpha=0.3)
        if not numeric:
            a.set_xticks(x, [r["value_text"] for r in rows], rotation=30, fontsize=7)
    a = axes[0, 2]
    for r, p in zip(rows, profiles, strict=True):
        if p is not None:
            a.plot(p[0], p[1], drawstyle="steps-mid", label=r["value_text"])
    a.set_xlabel("distance x (m)")
    a.set_ylabel("pile height (m)")
    a.set_title("pile profiles", fontsize=9)
    a.grid(alpha=0.3)
    if any(p is not None for p in profiles):
        a.legend(fontsize=7, title=info["parameter"], title_fontsize=7)
    else:
        a.text(
            0.5,
            0.5,
            "no pile profiles in the run summaries",
            ha="center",
            transform=a.transAxes,
            fontsize=8,
        )
    fig.suptitle(f"Sweep of {info['parameter']}: {Path(info['design']).name}", fontsize=10)
    fig.savefig(path, dpi=120)
    return fig
