"""``charge_scaling = "equivalent_cavity"``: a 3D hole narrower than the lattice becomes a
cavity one cell wide that holds the real charge's energy (assembly.charges, .boreholes,
.loads).

With k the section ratio s²/(πd²/4), the products start coupled in the cell at 1/k of the
isentrope's pressure, so at every relative opening V the work done, ∫ p dV_cav =
(V_cav0/k) ∫ p_is dV = V_charge ∫ p_is dV, is the real charge's; as the spacing falls to
the hole's width, k → 1 and the real hole comes back.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from click.testing import CliRunner

from conftest import block_3d
from rockblast.assembly import build_case
from rockblast.cli.main import cli
from rockblast.design.load import design_from_dict
from rockblast.errors import InputError, InputErrors
from rockblast.materials.eos.jwl import explosion_isentrope_C, isentrope_pressure

S = 0.25  # lattice spacing (m): 2.5 hole diameters
D, CHARGE = 0.1, 1.4  # block_3d's hole and charge (m)


def _data(scaling="equivalent_cavity", spacing=S, dim=3) -> dict:
    data = block_3d(resolution={"spacing": f"{spacing} m", "loading": "borehole_pressure"})
    data["bench"]["charge_scaling"] = scaling
    if dim == 2:
        data["dimension"] = 2
        data["bench"].pop("width")
        data["bench"]["spacing"] = "1.2 m"
        data["holes"][0]["collar"] = data["holes"][0]["collar"][:2]
    return data


def _design(scaling="equivalent_cavity", spacing=S, dim=3):
    return design_from_dict(_data(scaling, spacing, dim))


@pytest.fixture(scope="module")
def case():
    return build_case(_design(), loading="borehole_pressure")


def test_the_cavity_is_one_cell_holding_the_real_charge(case):
    wall, load = case.wall, case.loads[0]
    k = S**2 / (math.pi * D**2 / 4)
    assert wall.section_ratio[0] == pytest.approx(k, rel=1e-12)
    assert wall.cavity_volume[0] == pytest.approx(S * S * CHARGE, rel=1e-9)
    assert wall.charge_volume[0] == pytest.approx(math.pi * D**2 / 4 * CHARGE, rel=1e-12)
    # coupled in the cell, diluted by 1/k: the energy factor x volume is the real charge's
    assert load.charge_volume[0] == pytest.approx(wall.cavity_volume[0], rel=1e-9)
    assert load.factor[0] * load.charge_volume[0] == pytest.approx(wall.charge_volume[0], rel=1e-12)
    # no sliver of rock beside the hole: every core particle is at least half a cell thick
    assert case.state.dx0.min() >= 0.5 * S


def test_pressure_at_every_opening_is_the_isentrope_over_k(case):
    load, wall = case.loads[0], case.wall
    par = load.par[0]
    C = explosion_isentrope_C(par)
    x0 = load.x0
    k = wall.section_ratio[0]
    area = load.area
    for V in (1.0, 2.0, 7.5):
        # every face moves out by the same distance: the cavity grows to V times its start
        delta = (V - 1.0) * wall.cavity_volume[0] / area.sum()
        x = x0 + delta * load.normal
        p = load.pressure(1.0, x)  # long after the ramp
        expect = isentrope_pressure(par, C, V) / k
        np.testing.assert_allclose(p, expect, rtol=1e-9)


def test_a_hole_as_wide_as_the_cells_is_left_as_it_is():
    """At a spacing no coarser than the hole the option changes nothing: the same wall."""
    a = build_case(_design(spacing=0.1), loading="borehole_pressure").wall
    b = build_case(_design("slot", spacing=0.1), loading="borehole_pressure").wall
    assert a.section_ratio[0] == 1.0
    np.testing.assert_array_equal(a.area, b.area)
    np.testing.assert_array_equal(a.cavity_volume, b.cavity_volume)


def test_refused_in_2d_and_with_explicit_products(tmp_path):
    with pytest.raises(InputErrors) as info:
        _design(dim=2)
    assert [e.field for e in info.value.errors] == ["bench.charge_scaling"]
    with pytest.raises(InputError) as one:
        build_case(_design(), loading="explicit")
    assert one.value.field == "charge_scaling"
    import tomli_w

    path = tmp_path / "d.toml"
    path.write_text(tomli_w.dumps(_data(dim=2)))
    res = CliRunner().invoke(cli, ["check", str(path)])
    assert res.exit_code == 2 and "charge_scaling" in res.output


def test_check_warns_of_a_narrow_hole_kept_at_its_own_width():
    from rockblast.design import blast_summary

    def warned(design):
        return any("narrower than" in w for w in blast_summary(design)["warnings"])

    assert warned(_design("slot"))  # 100 mm hole, 250 mm particles
    assert not warned(_design())  # equivalent_cavity
    assert not warned(_design("slot", spacing=0.1))  # the hole as wide as the cells
