"""Unit parsing: every accepted spelling converts to SI, wrong units name the field."""

import pytest

from rockblast.errors import InputError
from rockblast.units import parse_quantity


@pytest.mark.parametrize(
    ("text", "dim", "si"),
    [
        ("89 mm", "length", 0.089),
        ("89mm", "length", 0.089),
        ("25 ms", "time", 0.025),
        ("7.94 GPa", "pressure", 7.94e9),
        ("2714 kg/m3", "density", 2714.0),
        ("1.1775 g/cm3", "density", 1177.5),
        ("5.448 km/s", "velocity", 5448.0),
        ("3e-5 1/s", "rate", 3e-5),
        ("3e-5 /s", "rate", 3e-5),
        ("1 in", "length", 0.0254),
        ("0.5 rad", "angle", 28.64788975654116),
        ("2.757 GPa", "energy_density", 2.757e9),
        (12.9, "length", 12.9),
        # spellings people write, read by pint (issue 16)
        ("0.85 g/cc", "density", 850.0),
        ("850 kg/m³", "density", 850.0),
        ("850 kg/m**3", "density", 850.0),
        ("2.6 t/m3", "density", 2600.0),
        ("37.5 lb", "mass", 37.5 * 0.45359237),
        ("25 msec", "time", 0.025),
        ("25 µs", "time", 25e-6),
        ("5.448 mm/us", "velocity", 5448.0),
        ("3 ft", "length", 3 * 0.3048),
        ("10 ksi", "pressure", 10 * 6894.757293168361e3),
        ("1 kbar", "pressure", 1e8),
        ("9.81 m/s2", "acceleration", 9.81),
        ("50 %", "dimensionless", 0.5),
        ("20 degC", "temperature", 293.15),
        ("3 kg/m", "linear_density", 3.0),
    ],
)
def test_conversions(text, dim, si):
    assert parse_quantity(text, dim) == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize("bad", ["3 kg", "fast", "12 wibbles", True, None, [1], "nan m"])
def test_bad_quantities_name_the_field(bad):
    with pytest.raises(InputError) as exc:
        parse_quantity(bad, "length", field="holes[0].diameter")
    assert exc.value.field == "holes[0].diameter"
    assert "holes[0].diameter" in str(exc.value)


def test_unknown_unit_message_is_unchanged():
    """The exact message of an unknown unit: the unit, the dimension and the units to use."""
    with pytest.raises(InputError) as exc:
        parse_quantity("12 wibbles", "length", field="bench.height")
    assert str(exc.value) == (
        "bench.height: unknown unit 'wibbles' for a length; use one of m, mm, cm, km, in, ft "
        "(got '12 wibbles')"
    )


@pytest.mark.parametrize(
    ("text", "dim", "said"),
    [
        ("3 kg", "length", "is a mass"),
        ("5 %", "angle", "is a dimensionless"),
        ("5 rad", "dimensionless", "is a angle"),
    ],
)
def test_wrong_dimension_names_both(text, dim, said):
    with pytest.raises(InputError, match=said):
        parse_quantity(text, dim, field="f")


def test_unit_lookup_is_cached():
    """After the first string with a unit, a parse costs a cache hit: 20,000 parses in well
    under a second (the pint registry is built once, never per call)."""
    import time

    from rockblast import units

    parse_quantity("1 mm", "length")
    t0 = time.perf_counter()
    for i in range(20_000):
        parse_quantity(f"{i} mm", "length")
    assert time.perf_counter() - t0 < 1.0
    assert units.registry.cache_info().currsize == 1
    assert units.UNITS["g/cc"] == (1000.0, "density")
