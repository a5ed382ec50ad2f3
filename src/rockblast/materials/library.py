"""The material library: TOML data files, each entry citing its source.

Built-in files live in ``materials/data/*.toml``; user files in the same format add
entries or override built-in ones of the same name (later files win). Format and the list
of entries: docs/materials.md. Errors name the file, the entry and the field.
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import functools
import re
import tomllib
from pathlib import Path

from rockblast.errors import InputError, did_you_mean
from rockblast.materials.bonded import BondedParticleParams
from rockblast.materials.burn import ProgrammedBurn
from rockblast.materials.material import Material
from rockblast.materials.registry import models
from rockblast.units import parse_quantity

DATA_DIR = Path(__file__).parent / "data"
TOP_KEYS = (
    "kind",
    "density",
    "source",
    "notes",
    "eos",
    "strength",
    "failure",
    "burn",
    "bonded",
    "extra",
)
# Dimensions by field name for model classes that do not declare UNITS.
_NAME_DIMS = {
    "G": "pressure",
    "E": "pressure",
    "K": "pressure",
    "yield_stress": "pressure",
    "hardening_modulus": "pressure",
    "cohesion": "pressure",
    "k": "pressure",
    "tension_cutoff": "pressure",
    "tensile_strength": "pressure",
    "shear_modulus": "pressure",
    "bulk_modulus": "pressure",
    "rho0": "density",
    "density": "density",
}


def _dimension(cls, name: str) -> str | None:
    dims = getattr(cls, "UNITS", {})
    if name in dims:
        return dims[name]
    if name in _NAME_DIMS:
        return _NAME_DIMS[name]
    if name.endswith("_deg") or "angle" in name:
        return "angle"
    return None  # unknown: numbers, or any unit string converted to SI


def parse_value(value, dim: str | None, field: str) -> float:
    """SI float of a parameter value for dimension ``dim`` (Pa² handled here)."""
    if dim == "pressure2":
        if isinstance(value, str):
            m = re.match(r"^\s*(\S+)\s*(\S+?)(\^2|2)\s*$", value)
            if m is None:
                raise InputError(field, value, "expected a pressure squared, e.g. '4 MPa^2'")
            factor = parse_quantity(f"1 {m.group(2)}", "pressure", field)
            return parse_quantity(m.group(1), "dimensionless", field) * factor * factor
        return parse_quantity(value, "dimensionless", field)
    if dim is None and isinstance(value, str):
        from rockblast.units import UNITS

        m = re.match(r"^\s*\S+\s+(.+?)\s*$", value)
        dim = UNITS.get(m.group(1), (1.0, "dimensionless"))[1] if m else "dimensionless"
    return parse_quantity(value, dim or "dimensionless", field)


def build_params(cls, table: dict, where: str, fill: dict | None = None):
    """Instantiate a parameter dataclass from a TOML table (units parsed, aliases mapped)."""
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    aliases = {k.upper(): v for k, v in getattr(cls, "ALIASES", {}).items()}
    kw: dict = {}
    for key, value in table.items():
        if key == "model":
            continue
        name = key if key in fields else aliases.get(key.upper())
        if name is None or name not in fields:
            close = difflib.get_close_matches(key, list(fields) + list(aliases), n=3)
            hint = f"; did you mean {', '.join(close)}?" if close else ""
            raise InputError(
                f"{where}.{key}",
                value,
                f"unknown parameter for '{getattr(cls, 'MODEL', cls.__name__)}'{hint}",
            )
        if name in kw:
            raise InputError(f"{where}.{key}", value, f"parameter {name} given twice")
        if name == "curve":
            kw[name] = tuple(tuple(map(float, row)) for row in value)
        elif fields[name].type in ("str", str):
            if not isinstance(value, str):
                raise InputError(f"{where}.{key}", value, "expected a string")
            kw[name] = value
        else:
            kw[name] = parse_value(value, _dimension(cls, name), f"{where}.{key}")
    for name, value in (fill or {}).items():
        if name in fields and name not in kw:
            kw[name] = value
    missing = [
        n
        for n, f in fields.items()
        if n not in kw
        and f.default is dataclasses.MISSING
        and f.default_factory is dataclasses.MISSING
    ]
    if missing:
        raise InputError(
            f"{where}.{missing[0]}", None, f"missing parameter (needed: {', '.join(missing)})"
        )
    try:
        return cls(**kw)
    except InputError as exc:
        raise InputError(f"{where}.{exc.field}", exc.value, exc.reason) from None


def _model_table(registry: dict, table, where: str, fill: dict):
    if not isinstance(table, dict):
        raise InputError(where, table, "expected a table with a 'model' key")
    model = table.get("model")
    if model not in registry:
        raise InputError(
            f"{where}.model", model, f"unknown model; known: {', '.join(sorted(registry))}"
        )
    return build_params(registry[model], table, where, fill)


def build_material(name: str, raw: dict, file: str) -> Material:
    """A validated :class:`Material` from one raw library entry."""
    where = f"{file}: {name}"
    if not isinstance(raw, dict):
        raise InputError(where, raw, "an entry must be a table")
    for key in raw:
        if key not in TOP_KEYS:
            raise InputError(
                f"{where}.{key}", raw[key], f"unknown key; allowed: {', '.join(TOP_KEYS)}"
            )
    for key in ("kind", "density", "source"):
        if key not in raw:
            raise InputError(f"{where}.{key}", None, "missing")
    rho = parse_quantity(raw["density"], "density", f"{where}.density")
    fill = {"rho0": rho, "density": rho}
    strength = failure = eos = burn = None
    if "strength" in raw:
        strength = _model_table(models("strength"), raw["strength"], f"{where}.strength", fill)
    if "failure" in raw:
        failure = _model_table(models("failure"), raw["failure"], f"{where}.failure", fill)
    if "eos" in raw:
        eos = _model_table(models("eos"), raw["eos"], f"{where}.eos", fill)
    elif hasattr(strength, "polynomial_eos"):
        eos = strength.polynomial_eos()  # RHT carries its own polynomial EOS
    if "burn" in raw:
        burn = build_params(ProgrammedBurn, raw["burn"], f"{where}.burn")
    extra = dict(raw.get("extra", {}))
    if "bonded" in raw:
        extra["bonded"] = build_params(BondedParticleParams, raw["bonded"], f"{where}.bonded")
    try:
        return Material(
            name=name,
            kind=raw["kind"],
            density=rho,
            eos=eos,
            strength=strength,
            failure=failure,
            burn=burn,
            source=str(raw["source"]),
            notes=str(raw.get("notes", "")),
            extra=extra,
        )
    except InputError as exc:
        raise InputError(f"{where}.{exc.field}", exc.value, exc.reason) from None


def read_library_file(path) -> dict[str, dict]:
    """Raw entries of one TOML library file (InputError naming the file when unreadable)."""
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise InputError("library", str(path), "file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(str(path), None, f"not valid TOML: {exc}") from None
    except UnicodeDecodeError:
        raise InputError(str(path), None, "not a UTF-8 text (TOML) file") from None
    return data


class Library:
    """Raw entries by name (with their file), built into Materials on demand."""

    def __init__(self, entries: dict[str, tuple[dict, str]]):
        self._entries = dict(entries)
        self._built: dict[str, Material] = {}

    def names(self) -> list[str]:
        return sorted(self._entries)

    def _check(self, name: str) -> None:
        if name not in self._entries:
            raise InputError(
                "material",
                name,
                "not in the material library (`rockblast materials` lists them)"
                + did_you_mean(name, self.names()),
            )

    def get(self, name: str) -> Material:
        self._check(name)
        if name not in self._built:
            raw, file = self._entries[name]
            self._built[name] = build_material(name, raw, file)
        return self._built[name]

    def entry(self, name: str) -> dict:
        """The raw entry as written in its file (values with units)."""
        self._check(name)
        return copy.deepcopy(self._entries[name][0])

    def file(self, name: str) -> str:
        self._check(name)
        return self._entries[name][1]

    def kind(self, name: str) -> str:
        self._check(name)
        return str(self._entries[name][0].get("kind", ""))


@functools.lru_cache(maxsize=1)
def _builtin_entries() -> tuple[tuple[str, dict, str], ...]:
    out = []
    for path in sorted(DATA_DIR.glob("*.toml")):
        for name, raw in read_library_file(path).items():
            out.append((name, raw, path.name))
    return tuple(out)


def load_library(extra_files=()) -> Library:
    """Built-in library plus user files (validated at load; later files override)."""
    entries: dict[str, tuple[dict, str]] = {}
    for name, raw, file in _builtin_entries():
        if name in entries:
            raise InputError(f"{file}: {name}", None, f"also defined in {entries[name][1]}")
        entries[name] = (raw, file)
    for path in extra_files:
        user = read_library_file(path)
        for name, raw in user.items():
            build_material(name, raw, str(path))  # fail early, naming file and entry
            entries[name] = (raw, str(path))
    return Library(entries)


@functools.lru_cache(maxsize=1)
def _default_library() -> Library:
    return load_library()


def _lib(extra_files) -> Library:
    return load_library(extra_files) if extra_files else _default_library()


def get_material(name: str, extra_files=()) -> Material:
    """The material ``name`` (InputError with close matches when unknown)."""
    return _lib(tuple(extra_files)).get(name)


def material_names(extra_files=()) -> list[str]:
    return _lib(tuple(extra_files)).names()


def material_kind(name: str, extra_files=()) -> str:
    return _lib(tuple(extra_files)).kind(name)


def material_density(name: str, extra_files=()) -> float:
    """Density (kg/m³) of the material ``name``."""
    return get_material(name, extra_files).density
