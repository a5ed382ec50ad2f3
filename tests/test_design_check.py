"""2D charge scaling: the default, the error without a spacing, and what `rockblast check`
prints for it (the section's charge next to the real row's, hand-computed)."""

from __future__ import annotations

import json
import math

import pytest
from click.testing import CliRunner

from rockblast.cli.main import cli
from rockblast.design import load_design
from rockblast.errors import InputErrors

RHO_ANFO = 931.0  # kg/m3, the library's anfo (published-cases.md §5)
D, L, S = 0.102, 10.0, 3.5  # hole (= charge) diameter, charge length, spacing (m)

# The design: 12 m bench, 102 mm holes, 3 m burden, 3.5 m spacing, ANFO.
ROW = """
name = "row"
[bench]
height = "12 m"
face_angle = "90 deg"
floor_in_front = "5 m"
rock_behind = "10 m"
rock_below = "3 m"
{bench}
[rock]
material = "el_aljibe_rock"
[[holes]]
collar = ["-3.0 m", "12 m"]
diameter = "102 mm"
length = "13.0 m"
[holes.charge]
explosive = "anfo"
length = "10.0 m"
[holes.stemming]
material = "el_aljibe_stemming"
length = "3.0 m"
[resolution]
spacing = "200 mm"
[run]
end_time = "50 ms"
output_interval = "5 ms"
"""


def _write(tmp_path, bench_lines: str):
    path = tmp_path / "row.toml"
    path.write_text(ROW.format(bench=bench_lines))
    return path


def _check(path, *args):
    return CliRunner().invoke(cli, ["check", str(path), *args])


def test_2d_default_is_the_row_equivalent_charge(tmp_path):
    d = load_design(_write(tmp_path, f'spacing = "{S} m"'))
    assert d.bench.charge_scaling == "equivalent_energy"


def test_3d_default_has_no_scaling_and_refuses_equivalent_energy(tmp_path):
    text = ROW.format(bench='width = "3.5 m"\nspacing = "3.5 m"').replace(
        'collar = ["-3.0 m", "12 m"]', 'collar = ["-3.0 m", "12 m", "1.75 m"]'
    )
    path = tmp_path / "d3.toml"
    path.write_text("dimension = 3\n" + text)
    assert load_design(path).bench.charge_scaling == "slot"
    path.write_text(
        "dimension = 3\n" + text.replace("[rock]", 'charge_scaling = "equivalent_energy"\n[rock]')
    )
    with pytest.raises(InputErrors) as info:
        load_design(path)
    assert [e.field for e in info.value.errors] == ["bench.charge_scaling"]


def test_2d_without_spacing_is_an_error_naming_both_fields(tmp_path):
    path = _write(tmp_path, "")
    with pytest.raises(InputErrors) as info:
        load_design(path)
    (err,) = info.value.errors
    assert err.field == "bench.charge_scaling"
    assert "bench.spacing" in str(err) and "slot" in str(err)
    res = _check(path)
    assert res.exit_code == 2 and "bench.charge_scaling" in res.stderr
    # stating the slot keeps a design without spacing valid
    assert load_design(_write(tmp_path, 'charge_scaling = "slot"')).bench.charge_scaling == "slot"


@pytest.mark.parametrize("mode", ["slot", "equivalent_energy"])
def test_check_prints_mode_section_and_row_charge(tmp_path, mode):
    path = _write(tmp_path, f'spacing = "{S} m"\ncharge_scaling = "{mode}"')
    res = _check(path, "--json")
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    row = RHO_ANFO * math.pi * D**2 / 4 * L / S  # Q/S, 21.7 kg/m
    slot = RHO_ANFO * D * L  # rho d L, 950 kg/m
    modelled = slot if mode == "slot" else row
    assert out["charge_scaling"] == mode
    assert out["row_charge_kg_per_m"][0] == pytest.approx(row, rel=1e-9)
    assert out["section_charge_modelled_kg_per_m"][0] == pytest.approx(modelled, rel=1e-9)
    assert out["section_to_row_charge"][0] == pytest.approx(modelled / row, rel=1e-9)
    warned = [w for w in out["warnings"] if "real row" in w]
    text = _check(path).stdout
    assert f"2D charge scaling: {mode}" in text
    assert f"{row:.2f}" in text and f"{modelled:.2f}" in text
    if mode == "slot":  # 4S/(pi d) = 43.7 x the row's charge: warned, text and JSON
        assert modelled / row == pytest.approx(4 * S / (math.pi * D))
        assert len(warned) == 1 and "43.7 x" in warned[0]
        assert "warning: holes[0]: the 2D section holds" in text
    else:
        assert warned == [] and "warning: holes[0]: the 2D section" not in text


def test_check_warns_only_beyond_a_factor_two(tmp_path):
    # slot / row = 4S/(pi d): S = 0.15 m gives 1.87 (no warning), S = 0.17 m gives 2.12
    for spacing, warned in ((0.15, False), (0.17, True)):
        path = _write(tmp_path, f'spacing = "{spacing} m"\ncharge_scaling = "slot"')
        out = json.loads(_check(path, "--json").stdout)
        ratio = out["section_to_row_charge"][0]
        assert ratio == pytest.approx(4 * spacing / (math.pi * D))
        assert any("real row" in w for w in out["warnings"]) is warned
