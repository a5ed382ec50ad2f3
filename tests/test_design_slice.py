"""A 3D slice between mirror planes (design/checks.py ``_symmetry``): the planes may hold a
hole's axis or stay clear of it, never cut it off-centre; with both sides mirrors the holes
and their images must make the row of ``bench.spacing``; a hole outside the width is named.
Each refusal is an InputError naming the field, and `rockblast check` exits with 2."""

from __future__ import annotations

import copy

import pytest
import tomli_w
from click.testing import CliRunner

from conftest import block_3d
from rockblast.cli.main import cli
from rockblast.design.load import design_from_dict
from rockblast.errors import InputErrors

W = 1.2  # slice width (m)
BASE = block_3d(z="0 m", width=f"{W} m")


def _design(z=0.0, spacing=None, sides=None, zs=None):
    data = copy.deepcopy(BASE)
    hole = data["holes"][0]
    data["holes"] = []
    for k, zk in enumerate(zs if zs is not None else [z]):
        h = copy.deepcopy(hole)
        h["collar"][2] = f"{zk} m"
        h["name"] = f"h{k}"
        data["holes"].append(h)
    if spacing is not None:
        data["bench"]["spacing"] = f"{spacing} m"
    if sides is not None:
        data["boundaries"] = sides
    return data


def _fields(data) -> list[str]:
    with pytest.raises(InputErrors) as info:
        design_from_dict(data)
    return [e.field for e in info.value.errors]


@pytest.mark.parametrize(
    "z, spacing",
    [(0.0, 2 * W), (W, 2 * W), (W / 2, W), (0.0, None), (0.4, None)],
)
def test_slices_that_make_their_row_are_accepted(z, spacing):
    """On a plane the slice holds half the hole and the row's spacing is 2·width; midway
    between the planes it holds a whole hole at spacing width; without a stated spacing a
    hole clear of both planes is accepted (the mirrors' row is then uneven, the user's
    choice)."""
    design_from_dict(_design(z, spacing))


def test_a_plane_cutting_a_hole_off_its_axis_is_refused():
    # axis 30 mm from z = 0, radius 50 mm: the mirror would make a lopsided double charge
    assert _fields(_design(0.03)) == ["holes[0].collar"]
    assert _fields(_design(W - 0.02)) == ["holes[0].collar"]


def test_a_cut_by_a_side_that_is_no_mirror_is_not_a_symmetry_error():
    sides = {"side_min": "fixed", "side_max": "fixed"}
    design_from_dict(_design(0.03, sides=sides))


@pytest.mark.parametrize(
    "z, spacing, zs",
    [
        (0.0, 3.0, None),  # mirrors make 2.4 m
        (W / 2, 2 * W, None),  # mirrors make 1.2 m
        (0.4, 0.8, None),  # images at ±0.4 + 2.4k: spacings 0.8 and 1.6
        (None, 1.2, [0.0, 0.3]),  # two holes in the row: uneven
    ],
)
def test_a_spacing_the_mirrors_do_not_make_is_refused(z, spacing, zs):
    assert _fields(_design(z, spacing, zs=zs)) == ["bench.spacing"]


def test_two_holes_on_both_planes_make_an_even_row():
    """Holes on z = 0 and z = width: images every width, so spacing = width."""
    design_from_dict(_design(spacing=W, zs=[0.0, W]))


def test_a_hole_outside_the_width_is_named_and_check_exits_2(tmp_path):
    data = _design(1.5)
    assert _fields(data) == ["holes[0].collar"]
    path = tmp_path / "slice.toml"
    path.write_text(tomli_w.dumps(data))
    res = CliRunner().invoke(cli, ["check", str(path)])
    assert res.exit_code == 2
    assert "holes[0].collar" in res.stderr and "bench.width" in res.stderr
