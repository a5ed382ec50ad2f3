"""Bonded specimens (rockblast.dem.specimen): reproducible from the seed, the porosity the
radii were drawn for, the locked-in stress relaxed, bad packings refused by name."""

import math

import numpy as np
import pytest

from conftest import sandstone_micro
from rockblast.dem import discs
from rockblast.dem.bonded import BondedDEMSystem, BondParams
from rockblast.dem.specimen import contact_stress, draw_radii, pack
from rockblast.errors import InputError

SAND = sandstone_micro()
BOX = (0.04, 0.04, 1.0e-3, 1.66e-3)  # width, height, r_min, r_max (m)


@pytest.fixture(scope="module")
def specimen():
    return pack(*BOX, 0.16, 2600.0, BondParams(**SAND), seed=3, sigma0=1e6)


def test_radii_are_drawn_for_the_target_porosity():
    w, h, r0, r1 = BOX
    r = draw_radii(w, h, r0, r1, 0.16, np.random.default_rng(3))
    assert 1.0 - np.sum(math.pi * r**2) / (w * h) == pytest.approx(0.16, rel=1e-12)
    bound = math.pi * r1**2 / (2 * 0.84 * w * h)  # the one scale factor f, |f − 1| ≤ this
    assert r.min() >= r0 * (1 - bound) and r.max() <= r1 * (1 + bound)


def test_packed_specimen_is_bonded_and_nearly_stress_free(specimen):
    sp = specimen
    kn = BondParams(**SAND).contact().kn
    area = sp.width * sp.height
    assert contact_stress(sp.state.x, sp.state.r, kn, area) == pytest.approx(sp.locked_stress)
    assert sp.locked_stress < 2e6  # from hundreds of MPa after the growth
    assert 0.16 <= sp.porosity < 0.22  # the relaxation's radius reduction, reported
    assert 2 * sp.bonds.n / sp.state.n > 3.0  # mean bonds per disc: a connected solid
    assert sp.floaters < 0.05 * sp.state.n
    inside = (sp.state.x - sp.state.r[:, None] > -1e-3 * BOX[2]).all() and (
        sp.state.x + sp.state.r[:, None] < np.array(BOX[:2]) + 1e-3 * BOX[2]
    ).all()
    assert inside


def test_packing_is_reproducible_from_the_seed():
    small = (0.016, 0.016, 1.0e-3, 1.66e-3, 0.16, 2600.0, BondParams(**SAND))
    a, b = pack(*small, seed=5), pack(*small, seed=5)
    assert np.array_equal(a.state.x, b.state.x) and np.array_equal(a.state.r, b.state.r)
    assert np.array_equal(a.bonds.pair, b.bonds.pair) and a.bonds.n > a.state.n
    c = pack(*small, seed=6)
    assert c.state.n != a.state.n or not np.array_equal(c.state.x, a.state.x)


def test_other_seed_other_specimen():
    w, h, r0, r1 = BOX
    a = draw_radii(w, h, r0, r1, 0.16, np.random.default_rng(3))
    b = draw_radii(w, h, r0, r1, 0.16, np.random.default_rng(4))
    assert a.size != b.size or not np.array_equal(a, b)


@pytest.mark.parametrize(
    ("field", "args"),
    [
        ("porosity", (0.04, 0.04, 1e-3, 1.66e-3, 0.05)),
        ("r_max", (0.04, 0.04, 2e-3, 1e-3, 0.16)),
        ("width", (0.005, 0.04, 1e-3, 1.66e-3, 0.16)),
        ("r_min", (0.04, 0.04, -1e-3, 1.66e-3, 0.16)),
    ],
)
def test_bad_packing_arguments_name_the_field(field, args):
    with pytest.raises(InputError, match=field):
        pack(*args, 2600.0, BondParams(**SAND))


def test_overlapping_or_degenerate_discs_are_refused():
    p = BondParams(**SAND)
    deep = discs([[0.0, 0.0], [0.01, 0.0]], 0.01, 2600.0)  # overlap of one radius
    with pytest.raises(InputError, match="discs"):
        BondedDEMSystem(deep, p)
    same = discs([[0.0, 0.0], [0.0, 0.0]], 0.01, 2600.0)  # coincident centres
    with pytest.raises(InputError, match="discs"):
        BondedDEMSystem(same, p)
    bad = discs([[0.0, np.nan], [0.05, 0.0]], 0.01, 2600.0)
    with pytest.raises(InputError, match="discs"):
        BondedDEMSystem(bad, p)
