"""Import LS-DYNA keyword cards into library entries (and write them as a TOML library).

Reads *MAT_HIGH_EXPLOSIVE_BURN (MAT_008), *EOS_JWL (EOS_002), *MAT_RHT (MAT_272),
*MAT_ELASTIC (MAT_001), *MAT_SOIL_AND_FOAM (MAT_005) and *PART (MID and EOSID links),
in fixed 10-character fields or comma-separated free format, ``$`` comments, optional
``_TITLE`` lines; card layouts follow the LS-DYNA Keyword Manual, vol. II. Values are
converted from a stated consistent unit system to SI. Long (20-character) format is not
read. Other keywords are skipped, and named: :func:`import_cards` lists every skipped card
(keyword, line, first field), :func:`import_lsdyna` warns about them.
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path

from rockblast.errors import InputError
from rockblast.materials.export import write_library_toml  # noqa: F401  (public API)
from rockblast.materials.library import build_material
from rockblast.materials.lsdyna_cards import (  # noqa: F401  (read_keyword_file: public API)
    _IDS,
    CARDS,
    Block,
    read_keyword_file,
    scan_keyword_file,
)

# (mass, length, time) of each unit system in kg, m, s
UNIT_SYSTEMS = {
    "kg-m-s": (1.0, 1.0, 1.0),
    "g-cm-us": (1e-3, 1e-2, 1e-6),
    "ton-mm-s": (1e3, 1e-3, 1.0),
    "g-mm-ms": (1e-3, 1e-3, 1e-3),
    "kg-mm-ms": (1.0, 1e-3, 1e-3),
}

_PRESSURE = {
    "PCJ",
    "K",
    "G",
    "SIGY",
    "A",
    "B",
    "E0",
    "SHEAR",
    "T1",
    "FC",
    "T2",
    "A1",
    "A2",
    "A3",
    "PEL",
    "PCO",
    "E",
    "BULK",
    "PC",
    *(f"P{i}" for i in range(1, 11)),
}
_DIMS = {
    "RO": "density",
    "D": "velocity",
    "E0C": "rate",
    "E0T": "rate",
    "EC": "rate",
    "ET": "rate",
    "A0": "pressure2",
}


def factors(units: str) -> dict[str, float]:
    """SI factor per dimension for a unit system name (InputError when unknown)."""
    if units not in UNIT_SYSTEMS:
        raise InputError(
            "units", units, f"unknown unit system; use one of {', '.join(UNIT_SYSTEMS)}"
        )
    m, l, t = UNIT_SYSTEMS[units]
    p = m / (l * t * t)
    return {
        "density": m / l**3,
        "pressure": p,
        "pressure2": p * p,
        "velocity": l / t,
        "rate": 1.0 / t,
        "energy_density": p,
        "dimensionless": 1.0,
    }


def _dimension(kind: str, name: str) -> str:
    if kind == "MAT_RHT" and name in ("A", "B"):
        return "dimensionless"  # failure-surface A and Lode B, not pressures
    if kind == "MAT_SOIL_AND_FOAM" and name in ("A1",):
        return "pressure"
    if kind == "MAT_SOIL_AND_FOAM" and name == "A2":
        return "dimensionless"
    return _DIMS.get(name, "pressure" if name in _PRESSURE else "dimensionless")


def _si(block: Block, conv: dict, skip=()) -> dict:
    # 15 significant digits: drop the last-bit noise of the unit conversion
    return {
        k: float(f"{v * conv[_dimension(block.keyword, k)]:.15g}")
        for k, v in block.fields.items()
        if k not in _IDS and k not in skip
    }


def _slug(text: str, fallback: str) -> str:
    slug = re.sub(r"[^a-z0-9]+", "_", text.lower()).strip("_")
    return slug or fallback


# Fields each keyword must give (the rest have LS-DYNA's defaults).
REQUIRED = {
    "MAT_HIGH_EXPLOSIVE_BURN": ("RO", "D", "PCJ"),
    "EOS_JWL": ("A", "B", "R1", "R2", "OMEG"),
    "MAT_ELASTIC": ("RO", "E"),
    "MAT_SOIL_AND_FOAM": ("RO", "G", "BULK"),
    "MAT_RHT": ("RO",),
}
# Plausibility (refused outside, the range named), SI: densities of foams to metal ores;
# detonation velocities of condensed explosives (about 1.5-9.5 km/s); Young's moduli of
# soils to steel; compressive strengths of weak rock to the strongest ceramics; Poisson's
# ratio of an isotropic elastic solid, -1 < nu < 0.5.
PLAUSIBLE = {
    "RO": (1.0, 25000.0, "kg/m3"),
    "D": (1000.0, 10000.0, "m/s"),
    "E": (1e5, 1e12, "Pa"),
    "FC": (1e5, 1e10, "Pa"),
    "PR": (-1.0, 0.5, ""),
}


def _require(f: dict, block: Block, where: str) -> None:
    for key in REQUIRED.get(block.keyword, ()):
        if key not in f:
            raise InputError(f"{where}.{key}", None, f"*{block.keyword} needs {key}")
    for key, (lo, hi, unit) in PLAUSIBLE.items():
        if key not in f:
            continue
        x = f[key]
        open_ = key == "PR"  # nu = -1 and 0.5 make K or G infinite
        if not (lo < x < hi if open_ else lo <= x <= hi):
            raise InputError(
                f"{where}.{key}",
                x,
                f"must lie between {lo:g} and {hi:g}"
                f"{' ' + unit if unit else ''}{' (exclusive)' if open_ else ''}"
                " in SI",
            )


def _entry(mat: Block, eos: Block | None, conv: dict, source: str, where: str) -> dict:
    f = _si(mat, conv)
    if "RO" not in f:
        raise InputError(f"{where}.RO", None, "missing density")
    _require(f, mat, where)
    raw = {"density": f["RO"], "source": source}
    if mat.keyword == "MAT_HIGH_EXPLOSIVE_BURN":
        if eos is None or eos.keyword != "EOS_JWL":
            raise InputError(
                where, mat.fields.get("MID"), "explosive without a *EOS_JWL (link them with *PART)"
            )
        e = _si(eos, conv)
        _require(e, eos, f"{where} *EOS_JWL {eos.fields.get('EOSID')}")
        if abs(eos.fields.get("V0", 1.0) - 1.0) > 1e-12 and eos.fields.get("V0", 0.0) != 0.0:
            raise InputError(f"{where}.V0", eos.fields["V0"], "rockblast's JWL starts at V0 = 1")
        raw.update(
            kind="explosive",
            burn={"D": f["D"], "P_CJ": f["PCJ"], "beta": int(f.get("BETA", 0.0))},
            eos={
                "model": "jwl",
                "A": e["A"],
                "B": e["B"],
                "R1": e["R1"],
                "R2": e["R2"],
                "omega": e["OMEG"],
                "E0": e.get("E0", 0.0),
            },
        )
    elif mat.keyword == "MAT_RHT":
        onempa = mat.fields.get("ONEMPA", 0.0)
        if onempa < 0:
            raise InputError(
                f"{where}.ONEMPA",
                onempa,
                "parameter generation from fc (ONEMPA < 0) is not supported: give the parameters",
            )
        raw.update(kind="rock", strength={"model": "rht", **_si(mat, conv, ("RO", "ONEMPA"))})
    elif mat.keyword == "MAT_ELASTIC":
        E, nu = f["E"], f.get("PR", 0.0)
        raw.update(
            kind="rock",
            strength={"model": "elastic", "G": E / (2 * (1 + nu))},
            eos={"model": "linear", "K": E / (3 * (1 - 2 * nu))},
        )
    elif mat.keyword == "MAT_SOIL_AND_FOAM":
        curve = [
            (f[f"EPS{i}"], f[f"P{i}"]) for i in range(1, 11) if f"EPS{i}" in f and f"P{i}" in f
        ]
        sf = {
            "model": "soil_and_foam",
            "G": f["G"],
            "K_unload": f["BULK"],
            "a0": f.get("A0", 0.0),
            "a1": f.get("A1", 0.0),
            "a2": f.get("A2", 0.0),
            "p_cut": f.get("PC", 0.0),
        }
        if curve:
            sf["curve"] = [list(c) for c in curve]
        raw.update(
            kind="stemming",
            strength=sf,
            eos={"model": "linear", "K": f["BULK"]},
            notes="EOS linear with K = BULK; the loading curve is kept in strength.curve",
        )
    return raw


def import_lsdyna(path, units: str, names: dict | None = None) -> list:
    """Materials (validated) from an LS-DYNA keyword file in the unit system ``units``;
    a UserWarning names the cards it skipped (:func:`import_cards` returns them).

    Names come from *PART headings (or ``mat_<MID>``); ``names`` maps MID -> name.
    """
    mats, skipped = import_cards(path, units, names)
    if skipped:
        warnings.warn(skipped_message(skipped), UserWarning, stacklevel=2)
    return mats


def skipped_message(skipped: list[dict]) -> str:
    shown = ", ".join(
        f"*{c['keyword']}" + (f" {c['id']}" if c.get("id") else "") + f" (line {c['line']})"
        for c in skipped
    )
    return f"skipped {len(skipped)} card(s) that rockblast does not read: {shown}"


def import_cards(path, units: str, names: dict | None = None) -> tuple[list, list[dict]]:
    """(materials, skipped cards) of a keyword file; see :func:`import_lsdyna` and
    :func:`scan_keyword_file`. An *EOS card that no material uses is skipped too."""
    path = Path(path)
    conv = factors(units)
    blocks, skipped = scan_keyword_file(path)
    mats = {str(b.fields.get("MID")): b for b in blocks if b.keyword.startswith("MAT_")}
    eoss = {str(b.fields.get("EOSID")): b for b in blocks if b.keyword.startswith("EOS_")}
    parts = [b for b in blocks if b.keyword == "PART"]
    if not mats:
        shown = f" (skipped: {', '.join('*' + c['keyword'] for c in skipped)})" if skipped else ""
        raise InputError("cards", str(path), f"no supported *MAT_ keyword found{shown}")
    links = {str(p.fields.get("MID")): p for p in parts}
    n_he = sum(m.keyword == "MAT_HIGH_EXPLOSIVE_BURN" for m in mats.values())
    out, used = [], set()
    for mid, mat in mats.items():
        part = links.get(mid)
        eos = eoss.get(str(part.fields.get("EOSID"))) if part is not None else None
        if eos is None and mat.keyword == "MAT_HIGH_EXPLOSIVE_BURN" and n_he == len(eoss) == 1:
            eos = next(iter(eoss.values()))  # a lone JWL card belongs to the lone explosive
        name = (names or {}).get(mid) or _slug(
            (part.title if part else "") or mat.title, f"mat_{mid}"
        )
        if eos is not None and mat.keyword == "MAT_HIGH_EXPLOSIVE_BURN":
            used.add(id(eos))
        linked = f" + *EOS_JWL {eos.fields.get('EOSID')}" if eos is not None else ""
        source = (
            f"LS-DYNA keyword file {path.name}: *{mat.keyword} MID {mid}{linked}, "
            f"units {units}; imported by rockblast"
        )
        where = f"{path.name}: *{mat.keyword} MID {mid}"
        out.append(build_material(name, _entry(mat, eos, conv, source, where), str(path)))
    for e in eoss.values():
        if id(e) not in used:
            skipped.append({"keyword": e.keyword, "line": e.line, "id": e.fields.get("EOSID")})
    skipped.sort(key=lambda c: c["line"])
    return out, skipped
