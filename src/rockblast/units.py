"""SI quantities from numbers or strings with units ("89 mm", "25 ms", "7.94 GPa", "0.8 g/cc").

Numbers are taken as SI already. Angles are the one exception users expect: plain
numbers for angles are degrees (as on every blast plan), strings may say "deg" or "rad".

Unit strings are read by pint (https://pint.readthedocs.io), so every unit people write
("g/cc", "kg/m³", "lb", "msec", "ksi", "ft") is understood without a table of our own;
"m3"-style exponents are read as powers ("kg/m3" is kg/m³). The registry is built once, on
the first string with a unit, and the SI factor of each unit string is cached, so a design
of thousands of quantities parses in milliseconds after that.
"""

from __future__ import annotations

import functools
import math
import re
from collections.abc import Iterator, Mapping

from rockblast.errors import InputError

# rockblast dimension -> pint dimensionality (as pint prints it) of its SI unit.
_SI = {
    "length": "meter",
    "time": "second",
    "pressure": "pascal",
    "density": "kg/m**3",
    "velocity": "m/s",
    "acceleration": "m/s**2",
    "mass": "kg",
    "energy": "joule",
    "specific_energy": "J/kg",
    "linear_density": "kg/m",
    "rate": "1/s",
    "angle": "degree",
    "dimensionless": "dimensionless",
    "temperature": "kelvin",
    "area": "m**2",
    "volume": "m**3",
}
DIMENSIONS = sorted(_SI)

# Energy per unit volume (JWL E0) has the dimension of a pressure; a powder factor that of
# a density.
_ALIASES = {
    "energy_density": "pressure",
    "stress": "pressure",
    "modulus": "pressure",
    "powder_factor": "density",
}

# The units an error message suggests for each dimension (any unit pint reads is accepted).
_SUGGESTED = {
    "length": ["m", "mm", "cm", "km", "in", "ft"],
    "time": ["s", "ms", "us", "min"],
    "pressure": ["Pa", "kPa", "MPa", "GPa", "bar", "kbar", "Mbar", "psi"],
    "density": ["kg/m3", "g/cm3", "g/cc", "t/m3"],
    "velocity": ["m/s", "km/s", "mm/us"],
    "acceleration": ["m/s2"],
    "mass": ["kg", "g", "t", "lb"],
    "energy": ["J", "kJ", "MJ", "GJ"],
    "specific_energy": ["J/kg", "kJ/kg", "MJ/kg"],
    "linear_density": ["kg/m"],
    "rate": ["1/s", "Hz"],
    "angle": ["deg", "rad"],
    "dimensionless": ["%"],
    "temperature": ["K", "degC"],
    "area": ["m2"],
    "volume": ["m3"],
}
# pint calls angles dimensionless; only these units make an angle (and none of them a
# plain ratio).
_ANGLE_UNITS = {"radian", "degree", "arcminute", "arcsecond", "turn", "gradian"}

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
# The number is atomic so that "3e-5 1/s" is not read as 3 with unit "e-5 1/s".
_QUANTITY = re.compile(rf"^\s*((?>{_NUMBER}))(?:\s*([^\s\d].*?)|\s+(\S.*?))?\s*$")
# "m3", "s2": a unit name directly followed by an exponent.
_POWER = re.compile(r"([A-Za-zµμ])(\d+)\b")


@functools.cache
def registry():
    """The shared pint registry (built once; its parsed definitions cached on disk)."""
    import pint

    try:
        return pint.UnitRegistry(cache_folder=":auto:")
    except OSError:  # no writable cache folder: build it in memory
        return pint.UnitRegistry()


def _pint_text(unit: str) -> str:
    text = _POWER.sub(r"\1**\2", unit.strip())
    return "1" + text if text.startswith("/") else text


@functools.cache
def _lookup(unit: str) -> tuple[float, float, str] | None:
    """(factor, offset, dimension) of a unit string: SI = number·factor + offset; None when
    pint does not know it. The dimension is one of DIMENSIONS, or pint's own wording."""
    ureg = registry()
    try:
        u = ureg.parse_units(_pint_text(unit))
    except Exception:  # pint's parser raises many kinds (tokenize, syntax, undefined unit)
        return None
    for dim, si in _SI.items():
        if dim == "angle" and not (set(u._units) and set(u._units) <= _ANGLE_UNITS):
            continue
        if dim == "dimensionless" and set(u._units) & _ANGLE_UNITS:
            continue
        if u.dimensionality == ureg.parse_units(si).dimensionality:
            zero = ureg.Quantity(0.0, u).to(si).magnitude
            one = ureg.Quantity(1.0, u).to(si).magnitude
            # 15 significant digits: drop the last-bit noise of pint's factor products
            # (g/cc is exactly 1000 kg/m3, not 999.9999999999999)
            return float(f"{one - zero:.15g}"), float(f"{zero:.15g}"), dim
    return 1.0, 0.0, str(u.dimensionality)


class _UnitTable(Mapping):
    """``UNITS[symbol] -> (factor to SI, dimension)`` for any unit string pint reads
    (lookups are cached; iteration lists only the suggested units)."""

    def __getitem__(self, unit: str) -> tuple[float, str]:
        hit = _lookup(unit) if isinstance(unit, str) and unit.strip() else None
        if hit is None or hit[2] not in _SI:
            raise KeyError(unit)
        return hit[0], hit[2]

    def __iter__(self) -> Iterator[str]:
        return (u for units in _SUGGESTED.values() for u in units)

    def __len__(self) -> int:
        return sum(len(v) for v in _SUGGESTED.values())


UNITS = _UnitTable()


def units_for(dimension: str) -> list[str]:
    """Unit symbols suggested for a dimension (for error messages)."""
    return list(_SUGGESTED.get(_ALIASES.get(dimension, dimension), []))


def parse_quantity(value: object, dimension: str, field: str = "value") -> float:
    """Convert ``value`` (number or "number unit") to SI for ``dimension``.

    Raises :class:`InputError` naming ``field`` when the unit is unknown, of the wrong
    dimension, or the number cannot be read.
    """
    dim = _ALIASES.get(dimension, dimension)
    if isinstance(value, bool):
        raise InputError(field, value, f"expected a {dimension} (number or string with unit)")
    if isinstance(value, int | float):
        x = float(value)
        if not math.isfinite(x):
            raise InputError(field, value, "must be a finite number")
        return x
    if not isinstance(value, str):
        raise InputError(field, value, f"expected a {dimension} (number or string with unit)")
    m = _QUANTITY.match(value)
    if m is None:
        raise InputError(field, value, f"cannot read a {dimension}: write e.g. '{_example(dim)}'")
    number, unit = float(m.group(1)), (m.group(2) or m.group(3) or "").strip()
    if not unit:
        return _finite(number, field, value)
    hit = _lookup(unit)
    if hit is None:
        raise InputError(
            field,
            value,
            f"unknown unit '{unit}' for a {dimension}; use one of "
            f"{', '.join(units_for(dim)) or 'plain numbers'}",
        )
    factor, offset, udim = hit
    if udim != dim:
        raise InputError(
            field,
            value,
            f"unit '{unit}' is a {udim}, but a {dimension} is "
            f"expected; use one of {', '.join(units_for(dim))}",
        )
    return _finite(number * factor + offset, field, value)


def _finite(x: float, field: str, value: object) -> float:
    """``x`` if it is finite: "1e400" reads as inf and "1e308 km" overflows to it."""
    if not math.isfinite(x):
        raise InputError(field, value, f"must be a finite number (it reads as {x} in SI units)")
    return x


def _example(dim: str) -> str:
    return {
        "length": "89 mm",
        "time": "25 ms",
        "pressure": "7.94 GPa",
        "density": "2714 kg/m3",
        "velocity": "5448 m/s",
        "angle": "11.5 deg",
        "mass": "37.5 kg",
    }.get(dim, "1.0")
