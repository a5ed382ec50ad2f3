"""Reading designs from TOML files and dicts; every failure is an InputErrors."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from typing import Any

from rockblast.design.model import Design
from rockblast.design.quantities import BASE_DIR
from rockblast.design.section import SectionDesign, looks_like_section
from rockblast.errors import InputError, InputErrors, did_you_mean

_LINE = re.compile(r"\(at line (\d+), column (\d+)\)")


def read_toml(path: str | Path) -> dict:
    """Parse a TOML file; syntax errors name the file, line and column."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise InputErrors(
            [InputError(str(p), str(p), f"cannot read the file: {exc.strerror or exc}")]
        ) from None
    try:
        # utf-8-sig: a byte-order mark (as some Windows editors write) is not TOML syntax
        return tomllib.loads(raw.decode("utf-8-sig"))
    except UnicodeDecodeError:
        raise InputErrors([InputError(str(p), str(p), "not a UTF-8 text file")]) from None
    except tomllib.TOMLDecodeError as exc:
        m = _LINE.search(str(exc))
        where = f"{p}:{m.group(1)}:{m.group(2)}" if m else str(p)
        reason = _LINE.sub("", str(exc)).strip()
        line = m and raw.decode("utf-8-sig").splitlines()[int(m.group(1)) - 1 : int(m.group(1))]
        shown = line[0].strip() if line else ""
        raise InputErrors([InputError(where, shown, f"invalid TOML: {reason}")]) from None


def design_from_dict(data: Any, base_dir: str | Path | None = None) -> Design | SectionDesign:
    """Validate a design given as a dict (as read from TOML or JSON): a bench blast
    (:class:`Design`), or with a ``[section]`` table a section of bonded-particle rock
    (:class:`rockblast.design.section.SectionDesign`).

    ``base_dir`` is where relative material-library paths are looked up (default: the
    current directory).
    """
    if not isinstance(data, dict):
        raise InputErrors(
            [InputError("design", type(data).__name__, "a design is a table (dict) of sections")]
        )
    base = Path(base_dir) if base_dir is not None else Path.cwd()
    token = BASE_DIR.set(str(base))
    if looks_like_section(data):  # a plane section of bonded-particle rock (the DEM)
        try:
            return SectionDesign.model_validate(data)
        finally:
            BASE_DIR.reset(token)
    try:
        return Design.model_validate(data)
    except InputErrors as exc:
        # Material names do not depend on the other fields: a misspelt explosive is named
        # with a misspelt unit elsewhere, not only once that is fixed.
        seen = {e.field for e in exc.errors}
        more = [e for e in _raw_material_errors(data, base) if e.field not in seen]
        if not more:
            raise
        raise InputErrors(exc.errors + more) from None
    finally:
        BASE_DIR.reset(token)


def _table(node: Any, key: str) -> Any:
    return node.get(key) if isinstance(node, dict) else None


def _list(node: Any, key: str) -> list:
    v = _table(node, key)
    return v if isinstance(v, list) else []


def _raw_slots(data: dict):
    """(field path, material name) of every material a raw design names."""
    rock = _table(data, "rock")
    yield "rock.material", _table(rock, "material")
    for key in ("layers", "inclusions", "joints"):
        for i, x in enumerate(_list(rock, key)):
            yield f"rock.{key}[{i}].material", _table(x, "material")
    holes = [(f"holes[{i}]", h) for i, h in enumerate(_list(data, "holes"))]
    if isinstance(_table(_table(data, "pattern"), "hole"), dict):
        holes.append(("pattern.hole", data["pattern"]["hole"]))
    for p, h in holes:
        charge = _table(h, "charge")
        yield f"{p}.charge.explosive", _table(charge, "explosive")
        for k, dk in enumerate(_list(charge, "decks")):
            yield f"{p}.charge.decks[{k}].explosive", _table(dk, "explosive")
        yield f"{p}.stemming.material", _table(_table(h, "stemming"), "material")
        for key in ("air_decks", "stemming_decks"):
            for k, dk in enumerate(_list(h, key)):
                yield f"{p}.{key}[{k}].material", _table(dk, "material")


def _raw_material_errors(data: dict, base: Path) -> list[InputError]:
    """Unknown material names of a raw design (none when its library files cannot be read:
    the design's own errors say why)."""
    from rockblast.materials.library import material_names

    files = _list(_table(data, "materials"), "library")
    paths = [base / f for f in files if isinstance(f, str)]
    if len(paths) != len(files) or not all(p.is_file() for p in paths):
        return []
    try:
        known = set(material_names(tuple(str(p.resolve()) for p in paths)))
    except (InputError, InputErrors):
        return []
    return [
        InputError(
            path,
            name,
            "not in the material library (see `rockblast materials`)" + did_you_mean(name, known),
        )
        for path, name in _raw_slots(data)
        if isinstance(name, str) and name not in known
    ]


def load_design(path: str | Path, preset: str | None = None) -> Design | SectionDesign:
    """Read and validate a design file; ``preset`` picks a named resolution preset."""
    p = Path(path)
    design = design_from_dict(read_toml(p), base_dir=p.resolve().parent)
    if preset is not None:
        try:
            design = design.at_resolution(preset)
        except InputError as exc:
            raise InputErrors([exc]) from None
    return design
