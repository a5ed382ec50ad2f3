"""A 3D hole whose axis lies in a slice's mirror plane is half in the slice.

The slice then holds half the hole: half its charge, half its cavity and the wall faces
on its side of the plane, and no particle on the plane itself (a particle there would
meet its own image at zero distance). Checked against the body doubled across the plane,
without a mirror: with a 200 mm hole at 100 mm spacing its lattice has a cell face on the
hole's axis by itself and is the slice's mirrored, so its wall is twice the slice's and,
run under the same borehole load, its motion is the slice's mirrored, to round-off.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from conftest import block_3d
from rockblast.assembly import build_case
from rockblast.design.load import design_from_dict

W = 0.6  # slice width (m): the hole on z = 0; the doubled body 0 <= z <= 2W, hole at W
D, CHARGE = 0.2, 1.4  # hole diameter (two cells of the 100 mm lattice) and charge (m)


def _design(z: float, width: float, sides=None):
    data = block_3d(z=f"{z} m", width=f"{width} m", bench_extra={"spacing": f"{2 * W} m"})
    data["holes"][0]["diameter"] = f"{D} m"
    if sides is not None:
        data["boundaries"] = sides
    return design_from_dict(data)


def _slice():
    return _design(0.0, W)


def _doubled():
    # no mirror on the hole's plane; the far sides are mirrors as the slice's z = W is
    return _design(W, 2 * W)


def _build(design):
    return build_case(design, loading="borehole_pressure")


def test_the_slice_holds_half_the_hole():
    case = _build(_slice())
    w = case.wall
    assert w.share[0] == pytest.approx(0.5, rel=1e-12)
    assert w.charge_volume[0] == pytest.approx(0.5 * math.pi * D**2 / 4 * CHARGE, rel=1e-12)
    # the cavity is the core cells' staircase over the charge: d x d/2 in section
    assert w.cavity_volume[0] == pytest.approx(0.5 * D * D * CHARGE, rel=1e-9)
    z = case.state.x[:, 2]
    assert z.min() > 0.1 * D  # nothing on the plane or beyond it, contents included
    assert np.all(case.wall.normal[:, 2] >= 0.0)  # no face pushes across the plane


def test_the_doubled_body_has_twice_the_wall():
    half = _build(_slice()).wall
    full = _build(_doubled()).wall
    assert full.share[0] == 1.0
    assert full.area.sum() == pytest.approx(2.0 * half.area.sum(), rel=1e-12)
    assert full.cavity_volume[0] == pytest.approx(2.0 * half.cavity_volume[0], rel=1e-12)
    assert full.charge_volume[0] == pytest.approx(2.0 * half.charge_volume[0], rel=1e-12)


def _run(case, steps: int):
    """Positions at build and velocities after ``steps`` steps of the case's stable step."""
    x0 = case.state.x.copy()
    s = case.solver()
    dt = s.stable_dt()
    for _ in range(steps):
        s.step(dt)
    v = np.empty_like(s.state.v)
    v[s.state.id] = s.state.v  # the solver sorts its particles; ids are the build rows
    return x0, v


def _face_velocity(x0, v, z_hole):
    """Mean outward velocity of the face particles within 0.2 m of the hole's plane, at
    1 m up the 2 m face."""
    face = (x0[:, 0] > -0.15) & (x0[:, 0] < 0.0)  # block_3d's vertical face is x = 0
    near = face & (np.abs(x0[:, 2] - z_hole) < 0.2) & (np.abs(x0[:, 1] - 1.0) < 0.3)
    return float(np.mean(v[near, 0]))


def test_the_slice_moves_as_the_doubled_body():
    steps = 200
    xh, vh = _run(_build(_slice()), steps)
    xf, vf = _run(_build(_doubled()), steps)
    uh, uf = _face_velocity(xh, vh, 0.0), _face_velocity(xf, vf, W)
    assert uh > 0.1  # the face is moving out
    # the doubled body's upper half is the slice shifted by W, particle for particle
    upper = xf[:, 2] > W
    dist, row = cKDTree(xh).query(xf[upper] - [0.0, 0.0, W])
    assert upper.sum() == len(xh) and dist.max() < 1e-9
    np.testing.assert_allclose(vf[upper], vh[row], rtol=0, atol=1e-9 * np.abs(vh).max())
    assert uf == pytest.approx(uh, rel=1e-9)


def test_the_hole_on_the_far_mirror_is_the_same_half():
    """The same hole on the other mirror (z = W, the slice reaching back to z = 0) holds
    the same half: the wall of the one is the other's mirrored."""
    a = _build(_slice()).wall
    b = _build(_design(W, W)).wall
    assert b.share[0] == pytest.approx(0.5, rel=1e-12)
    assert b.area.sum() == pytest.approx(a.area.sum(), rel=1e-12)
    assert np.all(b.normal[:, 2] <= 0.0)
