"""Design variants: one parameter value applied to a design, validated, run as a task.

A *parameter* is one of

- a dotted path into the design as written in TOML: ``bench.height``,
  ``holes[0].stemming.length``, ``holes[*].charge.explosive`` (``*``: every element),
  ``resolution.spacing``; values may carry units (``"2.5 m"``, ``"25 ms"``);
- ``delay``: the inter-row delay Δ (see :func:`firing_groups`);
- ``explosive_energy`` (a factor on the JWL A, B, C, E0), ``rock_tensile_strength`` (the
  RHT ft*) and ``material.ENTRY.TABLE.KEY`` (any library parameter): changed library
  entries, see :mod:`rockblast.study.materials`.

:func:`make_spec` validates a variant and returns plain data (picklable, for Dask);
:func:`run_variant` is the task body that calls :func:`rockblast.blast.run_blast`.
"""

from __future__ import annotations

import copy
import re
import tempfile
import time
from pathlib import Path

import numpy as np

from rockblast.blast import run_blast
from rockblast.design import design_from_dict, read_toml
from rockblast.errors import InputError, InputErrors
from rockblast.study.materials import ENERGY, TENSILE, change_material, with_materials
from rockblast.units import parse_quantity

DELAY = "delay"
NAMED = (DELAY, ENERGY, TENSILE)
#: Holes whose distance from the free face differs by less than this are one row (m).
ROW_TOL = 0.2
_TOKEN = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[(?:\d+|\*)\])*)$")


# -- dotted paths ------------------------------------------------------------------------
def parse_path(path: str) -> list:
    """Steps of a dotted path: str keys, int indices, ``"*"`` for every element."""
    steps: list = []
    for part in str(path).split("."):
        m = _TOKEN.match(part)
        if m is None:
            raise InputError(
                str(path),
                part,
                "not a design path (use e.g. "
                "holes[0].stemming.length or holes[*].charge.explosive)",
            )
        steps.append(m.group(1))
        steps += [s if s == "*" else int(s) for s in re.findall(r"\[(\d+|\*)\]", m.group(2))]
    return steps


def _walk(node, steps, path, value, prefix=""):
    """Set ``value`` at ``steps`` below ``node`` in place; raises naming the path."""
    step, rest = steps[0], steps[1:]
    if isinstance(step, str) and step != "*":
        if not isinstance(node, dict):
            raise InputError(path, value, f"'{prefix}' is not a table")
        here = f"{prefix}.{step}" if prefix else step
        if not rest:
            node[step] = copy.deepcopy(value)
            return
        if step not in node:
            raise InputError(path, value, f"the design has no '{here}'")
        _walk(node[step], rest, path, value, here)
        return
    if not isinstance(node, list):
        raise InputError(path, value, f"'{prefix}' is not a list")
    idx = range(len(node)) if step == "*" else [step]
    if step == "*" and not node:
        raise InputError(path, value, f"'{prefix}' is empty: [*] matches nothing")
    for i in idx:
        if i >= len(node):
            raise InputError(path, value, f"'{prefix}' has {len(node)} entries, no [{i}]")
        if rest:
            _walk(node[i], rest, path, value, f"{prefix}[{i}]")
        else:
            node[i] = copy.deepcopy(value)


def set_path(data: dict, path: str, value) -> dict:
    """A copy of ``data`` with ``value`` at the dotted ``path``."""
    out = copy.deepcopy(data)
    _walk(out, parse_path(path), path, value)
    return out


def get_path(data, path: str):
    """Value at ``path`` (the first element where the path has ``[*]``); None if absent."""
    node = data
    for step in parse_path(path):
        step = 0 if step == "*" else step
        try:
            node = node[step]
        except (KeyError, IndexError, TypeError):
            return None
    return node


# -- delays --------------------------------------------------------------------------------
def face_distance(design) -> np.ndarray:
    """Horizontal distance of each collar behind the face at the collar's height (m)."""
    b = design.bench
    out = []
    for h in design.holes:
        y = float(np.clip(h.collar[1], 0.0, b.height))
        out.append(float(b.face_x_at(y)) - float(h.collar[0]))
    return np.array(out)


def firing_groups(design) -> list[list[int]]:
    """Hole indices in firing groups ("rows"), first to fire first.

    Holes are ordered by their nominal delay, then by their distance from the free face;
    holes with the same nominal delay (to 1 µs) form one group. If every hole has the same
    delay (a design written without timing), rows are formed by position instead: holes
    whose distance from the face (:func:`face_distance`) differs by less than ``ROW_TOL``
    are one row, the row nearest the face first."""
    delay = np.round(np.array([h.delay for h in design.holes]) / 1e-6).astype(np.int64)
    dist = face_distance(design)
    order = np.lexsort((dist, delay))
    if np.unique(delay).size > 1:
        keys = delay[order]
        cuts = np.flatnonzero(np.diff(keys)) + 1
    else:
        cuts = np.flatnonzero(np.diff(dist[order]) >= ROW_TOL) + 1
    return [list(map(int, g)) for g in np.split(order, cuts)]


def delay_value(value) -> float:
    """An inter-row delay in s, refused when negative or beyond the design's time bound
    (checked here: a one-row design never applies it, so its validation would not)."""
    from rockblast.design.quantities import MAX_TIME_S

    delta = parse_quantity(value, "time", DELAY)
    if not 0.0 <= delta <= MAX_TIME_S:
        raise InputError(
            DELAY, value, f"an inter-row delay must lie between 0 and {MAX_TIME_S:g} s"
        )
    return delta


def apply_delay(raw: dict, design, delta: float) -> dict:
    """Raw design with group k of :func:`firing_groups` at delay k·Δ. Primers that carry a
    delay of their own keep their offset from their hole's delay."""
    out = copy.deepcopy(raw)
    for k, group in enumerate(firing_groups(design)):
        for i in group:
            new, old = round(k * delta, 12), design.holes[i].delay
            hole = out["holes"][i]
            hole["delay"] = new
            for j, p in enumerate(hole.get("primers", [])):
                if p.get("delay") is not None:
                    p["delay"] = design.holes[i].primers[j].delay + new - old
    return out


# -- variants ------------------------------------------------------------------------------
def _validated(raw, base_dir, entries, preset, folder):
    if entries:
        raw = with_materials(raw, entries, Path(folder) / "variant_materials.toml")
    design = design_from_dict(raw, base_dir=base_dir)
    if preset is not None:
        try:
            design.at_resolution(preset)
        except InputError as exc:
            raise InputErrors([exc]) from None
    return design


def si_value(parameter: str, value, design):
    """The applied value in SI (a float, or the text for a non-numeric field)."""
    if parameter == DELAY:
        return delay_value(value)
    if parameter in (ENERGY, TENSILE):
        return parse_quantity(value, "dimensionless", parameter)
    if parameter.startswith("material."):
        from rockblast.materials.library import parse_value

        try:
            return parse_value(value, None, parameter)
        except InputError:
            return value  # a text parameter (a model name)
    return get_path(design.to_dict(), parameter)


def make_spec(design_path, changes, *, preset=None, output, label=None, overrides=None) -> dict:
    """Validated task spec for one variant: ``changes`` is a list of (parameter, value)
    applied in order to the design file. Raises InputError/InputErrors before anything is
    written; the spec is plain data (picklable for Dask workers)."""
    design_path = Path(design_path)
    base_dir = str(design_path.resolve().parent)
    raw = read_toml(design_path)
    design = design_from_dict(raw, base_dir=base_dir)
    entries: dict = {}
    si = []
    for parameter, value in changes:
        if parameter == DELAY:
            raw = apply_delay(raw, design, delay_value(value))
        elif parameter in (ENERGY, TENSILE) or parameter.startswith("material."):
            try:
                entries = change_material(entries, design, parameter, value)
            except InputError as exc:
                if exc.field == parameter:
                    raise
                raise InputError(parameter, value, f"{exc.field}: {exc.reason}") from None
        else:
            if (
                preset not in (None, "default")
                and parameter.startswith("resolution.")
                and not parameter.startswith("resolution.presets.")
            ):
                raise InputError(
                    parameter,
                    value,
                    f"preset '{preset}' replaces the base resolution; sweep it without a preset",
                )
            raw = set_path(raw, parameter, value)
        with tempfile.TemporaryDirectory() as tmp:
            try:
                checked = _validated(raw, base_dir, entries, preset, tmp)
            except InputErrors as exc:
                bad = [e for e in exc.errors if e.field == parameter and "unknown key" in e.reason]
                if bad:
                    raise InputError(
                        parameter, value, "no such design field: " + bad[0].reason
                    ) from None
                lib = [e for e in exc.errors if e.field == "materials.library" and entries]
                if lib:  # the changed entry failed to build: name the parameter
                    why = re.sub(r"^cannot read: \S*variant_materials\.toml: ", "", lib[0].reason)
                    raise InputError(parameter, value, why) from None
                raise
        si.append(si_value(parameter, value, checked))
    return {
        "label": label,
        "design": raw,
        "base_dir": base_dir,
        "materials": entries,
        "preset": preset,
        "output": str(output),
        "overrides": overrides,
        "changes": [[p, v] for p, v in changes],
        "values_si": si,
    }


def run_variant(spec: dict, runner=None) -> dict:
    """Task body: validate the spec's design in its run folder and run it with ``runner``
    (a function with :func:`rockblast.blast.run_blast`'s signature, the default; tests give
    their own). Failures are returned, not raised, so that one bad variant does not end a
    sweep."""
    t0 = time.perf_counter()
    out = Path(spec["output"])
    result = {"label": spec.get("label"), "output": str(out), "values_si": spec["values_si"]}
    runner = run_blast if runner is None else runner
    try:
        raw = spec["design"]
        if spec["materials"]:
            raw = with_materials(
                raw, spec["materials"], out.parent / "_materials" / f"{out.name}.toml"
            )
        design = design_from_dict(raw, base_dir=spec["base_dir"])
        summary = runner(
            design,
            preset=spec["preset"],
            output=out,
            progress=False,
            overrides=spec.get("overrides"),
        )
        result.update(status="ok", summary=summary)
    except Exception as exc:  # noqa: BLE001 - reported per variant
        result.update(status="failed", error=f"{type(exc).__name__}: {exc}", summary=None)
    result["task_wall_s"] = time.perf_counter() - t0
    return result
