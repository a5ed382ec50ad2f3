"""Field types with units and the strict base model shared by every design object.

A field declared ``Length`` accepts a number (SI metres) or a string such as "89 mm" and
stores the SI float; the conversion is :func:`rockblast.units.parse_quantity`. Sign rules
(positive, non-negative) are separate annotated types so that an error says which rule broke.
Every model forbids unknown keys and is frozen; constructing one in code with bad values
raises :class:`~rockblast.errors.InputErrors`, never a raw pydantic error.
"""

from __future__ import annotations

from contextvars import ContextVar
from typing import Annotated, Any

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, ValidationError
from pydantic_core import PydanticCustomError

from rockblast.design.errors import RB_ERROR, translate
from rockblast.errors import InputError, did_you_mean
from rockblast.units import parse_quantity


def fail(reason: str) -> PydanticCustomError:
    """An error whose message the translator passes on unchanged."""
    return PydanticCustomError(RB_ERROR, "{reason}", {"reason": reason})


def _parser(dimension: str):
    def parse(value: Any) -> Any:
        if value is None:
            return None
        if isinstance(value, bool) or not isinstance(value, int | float | str):
            raise fail(f"expected a number (SI) or a string with a unit ({dimension})")
        try:
            return parse_quantity(value, dimension, "")
        except InputError as exc:
            raise fail(exc.reason) from None

    return parse


def _positive(x: float) -> float:
    if not x > 0.0:
        raise fail("must be positive")
    return x


def _nonnegative(x: float) -> float:
    if x < 0.0:
        raise fail("must not be negative")
    return x


def _fraction(x: float) -> float:
    if not 0.0 <= x <= 1.0:
        raise fail("must lie between 0 and 1")
    return x


def _range(lo: float, hi: float, unit: str = ""):
    def check(x: float) -> float:
        if not lo <= x <= hi:
            raise fail(f"must lie between {lo:g}{unit} and {hi:g}{unit}")
        return x

    return check


# Plausibility bounds (refused with the range named). Sizes: no blast domain, hole or
# coordinate exceeds 10 km, so a larger length is a typing error (and 1e300 m would
# overflow the derived quantities). Times: delays and run spans are seconds at most.
MAX_LENGTH_M = 1e4
MAX_TIME_S = 1e3
# Blast-hole diameters: 1 mm to 2 m refused outside (typical drilling 25-450 mm is a
# warning of `rockblast check`).
HOLE_DIAMETER_M = (1e-3, 2.0)
# Explosive densities: low-density ANFO ~500 to HMX ~1900 kg/m3; refused outside 100-2500.
EXPLOSIVE_DENSITY = (100.0, 2500.0)
# Coulomb friction of ground contact: measured values are below ~1.5.
MAX_FRICTION = 10.0


def _magnitude(limit: float, unit: str):
    def check(x: float) -> float:
        if abs(x) > limit:
            raise fail(
                f"must lie between -{limit:g} {unit} and {limit:g} {unit} (larger than any blast)"
            )
        return x

    return check


def quantity(dimension: str, *checks) -> Any:
    """``float`` annotated to parse ``dimension`` and run ``checks`` afterwards."""
    return Annotated[
        float, BeforeValidator(_parser(dimension)), *[AfterValidator(c) for c in checks]
    ]


_size = _magnitude(MAX_LENGTH_M, "m")
_span = _magnitude(MAX_TIME_S, "s")
Length = quantity("length", _size)
PositiveLength = quantity("length", _positive, _size)
NonNegLength = quantity("length", _nonnegative, _size)
# Particle spacings below 1 µm are no blast model (and 1e-300 m would overflow the count).
Spacing = quantity("length", _positive, _range(1e-6, MAX_LENGTH_M, " m"))
HoleDiameter = quantity("length", _positive, _range(*HOLE_DIAMETER_M, " m"))
Time = quantity("time", _nonnegative, _span)
PositiveTime = quantity("time", _positive, _span)
Density = quantity("density", _positive)
ExplosiveDensity = quantity("density", _positive, _range(*EXPLOSIVE_DENSITY, " kg/m3"))
Dimensionless = quantity("dimensionless")
Fraction = quantity("dimensionless", _fraction)
# Angles are degrees (plain numbers too, as on every blast plan).
Inclination = quantity("angle", _range(0.0, 180.0, "°"))
Azimuth = quantity("angle", _range(-360.0, 360.0, "°"))
FaceAngle = quantity("angle", _range(1.0, 90.0, "°"))
Dip = quantity("angle", _range(0.0, 90.0, "°"))
Friction = quantity("dimensionless", _nonnegative, _range(0.0, MAX_FRICTION))


def _point(value: list[float]) -> list[float]:
    if len(value) not in (2, 3):
        raise fail(f"expected [x, y] (2D) or [x, y, z] (3D), got {len(value)} numbers")
    return value


def _point2(value: list[float]) -> list[float]:
    if len(value) != 2:
        raise fail(f"expected [x, y] in the vertical section, got {len(value)} numbers")
    return value


Point = Annotated[list[Length], AfterValidator(_point)]
Point2 = Annotated[list[Length], AfterValidator(_point2)]


# Nesting depth of validation: a custom __init__ makes pydantic validate nested tables
# through it too, so only the outermost call names a model-level error after its class.
_DEPTH: ContextVar[int] = ContextVar("rockblast_design_depth", default=0)
# Directory that relative paths in the design are resolved against.
BASE_DIR: ContextVar[str | None] = ContextVar("rockblast_design_base_dir", default=None)


def _validated(cls, call):
    token = _DEPTH.set(_DEPTH.get() + 1)
    try:
        return call()
    except ValidationError as exc:
        raise translate(exc, cls, outermost=_DEPTH.get() == 1) from None
    finally:
        _DEPTH.reset(token)


class Model(BaseModel):
    """Strict, frozen base: unknown keys refused; errors become InputErrors with dotted paths."""

    model_config = ConfigDict(
        extra="forbid", frozen=True, populate_by_name=True, validate_default=False
    )

    def __init__(self, /, **data: Any) -> None:
        _validated(type(self), lambda: super(Model, self).__init__(**data))

    @classmethod
    def model_validate(cls, obj: Any, **kwargs: Any):  # type: ignore[override]
        return _validated(cls, lambda: super(Model, cls).model_validate(obj, **kwargs))


def unknown_preset(name: str, names) -> InputError:
    """The error for a resolution preset a design does not have (bench and section)."""
    names = list(names)
    return InputError(
        "resolution.preset",
        name,
        f"no such preset (available: {', '.join(names)}){did_you_mean(name, names)}",
    )
