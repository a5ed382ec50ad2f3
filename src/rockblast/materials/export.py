"""Materials out: JSON with unit-suffixed keys, human tables, and library TOML files."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import tomli_w

from rockblast.materials.library import _dimension

SUFFIX = {
    "density": "_kg_m3",
    "pressure": "_Pa",
    "modulus": "_Pa",
    "stress": "_Pa",
    "energy_density": "_J_m3",
    "pressure2": "_Pa2",
    "velocity": "_m_s",
    "rate": "_1_s",
    "angle": "_deg",
    "specific_energy": "_J_kg",
    "length": "_m",
}
SHOW_UNIT = {
    "density": "kg/m3",
    "velocity": "m/s",
    "rate": "1/s",
    "angle": "deg",
    "specific_energy": "J/kg",
    "pressure2": "Pa^2",
    "length": "m",
}
_SECTIONS = ("eos", "strength", "failure", "burn")


def _params(obj) -> list[tuple[str, object, str | None]]:
    """(field, value, dimension) of a parameter dataclass, None values left out."""
    out = []
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if value is None or f.name == "curve":
            continue
        out.append((f.name, value, _dimension(type(obj), f.name)))
    return out


def _key(name: str, dim: str | None) -> str:
    suffix = SUFFIX.get(dim or "", "")
    return name if not suffix or name.endswith(suffix) else name + suffix


def _section_dict(obj, with_model: bool = True) -> dict:
    out = {"model": obj.MODEL} if with_model and hasattr(obj, "MODEL") else {}
    out.update({_key(n, d): v for n, v, d in _params(obj)})
    return out


def cj_summary(mat) -> dict | None:
    """CJ consistency of an explosive's JWL set against its burn D and P_CJ."""
    if mat.kind != "explosive":
        return None
    from rockblast.materials.detonation import cj_consistency

    rep = cj_consistency(mat.eos, mat.burn.D, mat.burn.P_CJ)
    return {
        "D_cj_m_s": rep.cj.D,
        "P_cj_Pa": rep.cj.P_CJ,
        "V_cj": rep.cj.V_CJ,
        "D_mismatch": rep.D_mismatch,
        "P_CJ_mismatch": rep.P_CJ_mismatch,
        "consistent": rep.consistent,
        "message": rep.message(),
    }


def material_to_dict(mat) -> dict:
    """All parameters in SI with unit-suffixed keys (for ``--json``)."""
    out = {
        "name": mat.name,
        "kind": mat.kind,
        "density_kg_m3": mat.density,
        "source": mat.source,
        "notes": mat.notes,
    }
    for sec in _SECTIONS:
        obj = getattr(mat, sec)
        if obj is not None:
            out[sec] = _section_dict(obj)
    if mat.bonded is not None:
        out["bonded"] = _section_dict(mat.bonded, with_model=False)
    extra = {k: v for k, v in mat.extra.items() if k != "bonded"}
    if extra:
        out["extra"] = extra
    cj = cj_summary(mat)
    if cj is not None:
        out["cj"] = cj
    return out


def format_value(value, dim: str | None) -> tuple[str, str]:
    """Readable (number, unit) for a human table."""
    if not isinstance(value, int | float) or isinstance(value, bool):
        return str(value), ""
    if dim in ("pressure", "energy_density", "modulus", "stress"):
        for factor, unit in ((1e9, "GPa"), (1e6, "MPa"), (1e3, "kPa")):
            if abs(value) >= factor:
                return f"{value / factor:.6g}", unit
        return f"{value:.6g}", "Pa"
    return f"{value:.6g}", SHOW_UNIT.get(dim or "", "")


def material_rows(mat) -> list[tuple[str, str, str]]:
    """(parameter, value, unit) rows for ``rockblast materials NAME``."""
    rows = [("density", *format_value(mat.density, "density"))]
    for sec in (*_SECTIONS, "bonded"):
        obj = mat.bonded if sec == "bonded" else getattr(mat, sec)
        if obj is None:
            continue
        rows.append((f"[{sec}]", getattr(obj, "MODEL", ""), ""))
        rows += [(f"  {n}", *format_value(v, d)) for n, v, d in _params(obj)]
    return rows


# --- library TOML files ----------------------------------------------------------------
def material_to_table(mat) -> dict:
    """A library entry (SI numbers) that :func:`load_library` reads back to ``mat``."""
    out = {"kind": mat.kind, "density": mat.density, "source": mat.source}
    if mat.notes:
        out["notes"] = mat.notes
    for sec in _SECTIONS:
        obj = getattr(mat, sec)
        if obj is not None:
            table = {"model": obj.MODEL} if hasattr(obj, "MODEL") else {}
            table.update({n: v for n, v, _ in _params(obj)})
            out[sec] = table
    if mat.bonded is not None:
        out["bonded"] = {n: v for n, v, _ in _params(mat.bonded)}
    extra = {k: v for k, v in mat.extra.items() if k != "bonded"}
    if extra:
        out["extra"] = extra
    return out


def dumps_library(entries: dict[str, dict], header: str = "") -> str:
    """TOML text of raw library entries (one table per entry, sub-tables per section),
    written by tomli-w; non-finite numbers are refused (a library holds measured values)."""
    _finite_only(entries)
    head = "".join(f"# {h}\n" for h in header.splitlines())
    return head + ("\n" if head else "") + tomli_w.dumps(entries)


def _finite_only(node) -> None:
    if isinstance(node, dict):
        for v in node.values():
            _finite_only(v)
    elif isinstance(node, list | tuple):
        for v in node:
            _finite_only(v)
    elif isinstance(node, float) and not math.isfinite(node):
        raise ValueError(f"cannot write {node} to TOML")


def write_library_toml(materials, path, header: str = "") -> Path:
    """Write Materials as a user library file (SI numbers) readable by ``load_library``."""
    path = Path(path)
    entries = {m.name: material_to_table(m) for m in materials}
    path.write_text(dumps_library(entries, header), encoding="utf-8")
    return path
