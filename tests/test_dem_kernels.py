"""The DEM's Numba kernels against their NumPy twins (rockblast.dem.reference)."""

import numpy as np
import pytest

from rockblast.dem import ContactParams, chain, roof
from rockblast.dem import kernels as nb
from rockblast.dem import reference as ref
from rockblast.dem.state import pair_row, pair_table


def _scene(seed=3, n=120):
    rng = np.random.default_rng(seed)
    r = rng.uniform(0.05, 0.2, n)
    x = np.column_stack([rng.uniform(-1.0, 3.0, n), rng.uniform(-0.1, 2.2, n)])
    v = rng.normal(0.0, 2.0, (n, 2))
    w = rng.normal(0.0, 10.0, n)
    m = 2700 * np.pi * r**2
    inv_m, inv_i = 1.0 / m, 2.0 / (m * r**2)
    inv_m[:5] = 0.0  # fixed obstacles
    inv_i[5:10] = 0.0  # non-rotating
    active = (rng.uniform(size=n) > 0.1).astype(np.uint8)
    x[10], r[10], active[10] = (0.1, 1.1), 0.15, 1  # over the crest: a corner contact
    x[11:14], r[11:14] = [(1.0, 1.0), (2.0, 1.2), (1.5, 0.5)], (0.6, 0.5, 0.7)  # big ones
    # ground with a crest (convex corner) and a toe, and a roof
    walls = chain([[-5.0, 1.0], [0.0, 1.0], [0.5, 0.0], [6.0, 0.0]]) + roof(2.0, -5.0, 6.0)
    return x, v, w, r, inv_m, inv_i, active, walls


def _agree(a, b):
    np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-9 * (1 + np.abs(b).max()))


@pytest.mark.parametrize("layered", [False, True])
def test_search_and_contact_forces_agree_with_the_numpy_twins(layered):
    """One contact group, and two (a soft and a hard layer: discs of random groups, the
    mixed pairs with the series stiffness and the smaller friction of pair_table)."""
    x, v, w, r, inv_m, inv_i, active, walls = _scene()
    hard = ContactParams(kn=1e7, restitution=0.4, friction=0.5, rolling=0.2)
    soft = ContactParams(kn=2e6, restitution=0.4, friction=0.1, rolling=0.2, kt_ratio=0.5)
    par = pair_table([hard, soft] if layered else hard)
    group = (np.arange(len(r)) % 2) if layered else np.zeros(len(r), np.int64)
    dt = 1e-5
    keys = nb.find_pairs(x, r, active, nb.cell_size(r))
    assert np.sum(2 * r > nb.cell_size(r)) >= 3
    np.testing.assert_array_equal(keys, ref.find_pairs(x, r, active))
    assert keys.size > 20
    wk = nb.find_wall_contacts(
        x, r, active, walls.a, walls.b, walls.corner, walls.before, walls.after
    )
    np.testing.assert_array_equal(wk, ref.find_wall_contacts(x, r, active, walls))
    assert wk.size > 5 and np.any(wk % walls.n >= walls.a.shape[0])  # a corner contact
    rng = np.random.default_rng(1)
    # history: half of the contacts existed before, with springs at or beyond the limit
    old = np.sort(rng.choice(keys, keys.size // 2, replace=False))
    oxi, omk = rng.normal(0, 1e-3, old.size), rng.normal(0, 5.0, old.size)
    wold = np.sort(rng.choice(wk, wk.size // 2, replace=False))
    wxi, wmk = rng.normal(0, 0.5, wold.size), rng.normal(0, 5e3, wold.size)
    for kind in ("pairs", "walls"):
        f, tq, fd, td, en = (
            np.zeros((len(r), 2)),
            np.zeros(len(r)),
            np.zeros((len(r), 2)),
            np.zeros(len(r)),
            np.zeros(2),
        )
        if kind == "pairs":
            xi, mk = nb.pair_forces(
                x, v, w, r, inv_m, inv_i, keys, old, oxi, omk, par, group, dt, f, tq, fd, td, en
            )
            want = ref.pair_forces(x, v, w, r, inv_m, inv_i, keys, old, oxi, omk, par, dt, group)
        else:
            arrays = (walls.a, walls.b, walls.corner)
            xi, mk = nb.wall_forces(
                x, v, w, r, inv_m, inv_i, arrays, wk, wold, wxi, wmk, par, group, dt, f, tq,
                fd, td, en,
            )  # fmt: skip
            want = ref.wall_forces(
                x, v, w, r, inv_m, inv_i, walls, wk, wold, wxi, wmk, par, dt, group
            )
        for got, exp in zip((f, tq, fd, td, xi, mk, en), want, strict=True):
            _agree(got, exp)
        # some contacts slide or roll at their limit (the random springs of the layered
        # scene, beyond the soft group's limits, give a slip work of either sign)
        assert en[0] > 0 if not layered else en[0] != 0


def test_mixed_pair_is_the_two_discs_in_series():
    """PFC2D: each disc a spring 2tE*; two of one rock in series give tE* (k_n of the group),
    a hard–soft pair 2k_a k_b/(k_a + k_b); the friction the smaller one."""
    a, b = ContactParams(kn=51e9, friction=1.0, kt_ratio=1.0), ContactParams(kn=2.5e9, friction=0.2)
    row = pair_row(a, b)
    assert row[0] == pytest.approx(1.0 / (1 / (2 * 51e9) + 1 / (2 * 2.5e9)), rel=1e-14)
    assert row[4] == 0.2
    np.testing.assert_allclose(pair_row(a, a), a.array(), rtol=1e-15)
    np.testing.assert_array_equal(pair_table([a, b])[1, 1], b.array())


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_search_with_widely_spread_sizes_finds_exactly_the_brute_force_pairs(seed):
    """Fragments from a few mm to metres: a tenth of the discs are 'big' for the cell, and
    they must find every small and big neighbour once (no missing or doubled pair)."""
    rng = np.random.default_rng(seed)
    n = 600
    r = np.exp(rng.normal(np.log(0.05), 0.8, n))
    x = rng.uniform(0.0, 4.0, (n, 2))
    active = (rng.uniform(size=n) > 0.05).astype(np.uint8)
    cell = nb.cell_size(r)
    assert np.sum(2 * r > cell) > 30
    keys = nb.find_pairs(x, r, active, cell)
    np.testing.assert_array_equal(keys, ref.find_pairs(x, r, active))
    assert keys.size > 500 and np.unique(keys).size == keys.size
