"""[pattern]: holes generated from burden × spacing × rows, checked against collars computed
by hand; mutually exclusive with [[holes]]; its errors name pattern fields."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest

from rockblast.design import design_from_dict, read_toml
from rockblast.errors import InputErrors

MINIMAL = Path(__file__).resolve().parents[1] / "examples" / "minimal.toml"


def _with_pattern(**pattern):
    raw = read_toml(MINIMAL)
    hole = raw.pop("holes")[0]
    del hole["collar"], hole["name"]
    raw["pattern"] = {"hole": hole, **pattern}
    return raw


def _errors(raw) -> list:
    with pytest.raises(InputErrors) as exc:
        design_from_dict(raw)
    return exc.value.errors


def test_staggered_3d_pattern_matches_hand_computation():
    raw = _with_pattern(
        burden="3 m",
        spacing="3.5 m",
        rows=2,
        holes_per_row=3,
        stagger=True,
        first_collar=["-5.116 m", "12 m", "1.75 m"],
        row_delay="25 ms",
        hole_delay="9 ms",
    )
    raw["dimension"] = 3
    bench = raw["bench"]
    del bench["spacing"], bench["charge_scaling"]
    bench["width"] = "12.25 m"
    d = design_from_dict(raw)
    # By hand: rows 3 m apart towards -x, holes 3.5 m apart along z, the second row shifted
    # by half a spacing (1.75 m); delays 25 ms per row plus 9 ms per hole.
    expected = [
        ("R1H1", [-5.116, 12.0, 1.75], 0.000),
        ("R1H2", [-5.116, 12.0, 5.25], 0.009),
        ("R1H3", [-5.116, 12.0, 8.75], 0.018),
        ("R2H1", [-8.116, 12.0, 3.50], 0.025),
        ("R2H2", [-8.116, 12.0, 7.00], 0.034),
        ("R2H3", [-8.116, 12.0, 10.50], 0.043),
    ]
    assert [h.name for h in d.holes] == [n for n, _, _ in expected]
    for h, (_, collar, delay) in zip(d.holes, expected, strict=True):
        assert h.collar == pytest.approx(collar, abs=1e-12)
        assert h.delay == pytest.approx(delay, abs=1e-15)
        assert h.diameter == pytest.approx(0.102) and h.charge.length == pytest.approx(10.7)
        assert h.length == pytest.approx(13.0 / 0.984807753012208, rel=1e-12)  # 13 m / cos 10°


def test_2d_pattern_equals_the_holes_written_out():
    d = design_from_dict(
        _with_pattern(burden="3 m", spacing="3.5 m", rows=2, first_collar=["-5.116 m", "12 m"])
    )
    raw = read_toml(MINIMAL)
    second = copy.deepcopy(raw["holes"][0])
    second.update(name="R2", collar=["-8.116 m", "12 m"])
    raw["holes"][0]["name"] = "R1"
    raw["holes"].append(second)
    by_hand = design_from_dict(raw)
    assert d.to_dict() == by_hand.to_dict()
    assert d.pattern is not None and d.pattern.rows == 2
    assert design_from_dict(d.to_dict()).to_dict() == d.to_dict()  # to_dict reads back


def test_2d_pattern_fills_the_section_spacing():
    raw = _with_pattern(burden="3 m", spacing="4 m", rows=1, first_collar=["-5.116 m", "12 m"])
    del raw["bench"]["spacing"]
    assert design_from_dict(raw).bench.spacing == pytest.approx(4.0)
    raw["bench"]["spacing"] = "3.5 m"
    (e,) = _errors(raw)
    assert e.field == "bench.spacing" and "pattern.spacing" in e.reason


def test_pattern_and_holes_are_exclusive():
    raw = _with_pattern(burden="3 m", spacing="3.5 m", first_collar=["-5.116 m", "12 m"])
    raw["holes"] = read_toml(MINIMAL)["holes"]
    (e,) = _errors(raw)
    assert e.field == "pattern" and "not both" in e.reason


@pytest.mark.parametrize(
    ("change", "field", "said"),
    [
        ({"holes_per_row": 2}, "pattern.holes_per_row", "one hole per row"),
        ({"stagger": True}, "pattern.stagger", "3D only"),
        ({"burden": "-3 m"}, "pattern.burden", "positive"),
        ({"rows": 0}, "pattern.rows", "greater than or equal to 1"),
        ({"first_collar": ["-5 m", "12 m", "1 m"]}, "pattern.first_collar", "2 coordinates"),
        ({"bruden": "3 m"}, "pattern.bruden", "did you mean `burden`"),
    ],
)
def test_pattern_errors_name_the_field(change, field, said):
    raw = _with_pattern(burden="3 m", spacing="3.5 m", first_collar=["-5.116 m", "12 m"])
    raw["pattern"].update(change)
    errs = _errors(raw)
    assert any(e.field == field and said in e.reason for e in errs), [str(e) for e in errs]


def test_template_errors_are_named_once_under_pattern_hole():
    raw = _with_pattern(burden="3 m", spacing="3.5 m", rows=3, first_collar=["-5.116 m", "12 m"])
    raw["pattern"]["hole"]["diameter"] = "5 m"
    (e,) = _errors(raw)
    assert e.field == "pattern.hole.diameter"
    raw["pattern"]["hole"]["diameter"] = "102 mm"
    raw["pattern"]["hole"]["charge"]["explosive"] = "Mong_Son_ANFO"
    (e,) = _errors(raw)
    assert e.field == "pattern.hole.charge.explosive" and "`mong_son_anfo`" in e.reason
    assert "R1, R2, R3" in e.reason
    raw["pattern"]["hole"]["charge"]["explosive"] = "mong_son_anfo"
    # rows 4 and 5 (collars at x = -14.1 and -17.1 m) lie behind the model's back (-12.1 m)
    raw["pattern"]["rows"] = 5
    errs = _errors(raw)
    assert [e.field for e in errs] == ["pattern", "pattern"]
    assert "(hole R4)" in errs[0].reason and "(hole R5)" in errs[1].reason


def test_pattern_errors_come_with_the_other_sections_errors():
    raw = _with_pattern(burden="-3 m", spacing="3.5 m", first_collar=["-5.116 m", "12 m"])
    raw["bench"]["height"] = "12 mx"
    raw["run"]["end_tme"] = "1 s"
    fields = {e.field for e in _errors(raw)}
    assert fields == {"pattern.burden", "bench.height", "run.end_tme"}
