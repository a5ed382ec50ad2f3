"""The DEM's Numba kernels against their NumPy twins (rockblast.dem.reference)."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from rockblast.dem import ContactParams, bond_loop, chain, roof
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
@pytest.mark.parametrize("flung", [False, True])
def test_search_with_widely_spread_sizes_finds_exactly_the_brute_force_pairs(seed, flung):
    """Fragments from a few mm to metres: a tenth of the discs are 'big' for the cell, and
    they must find every small and big neighbour once (no missing or doubled pair).
    ``flung``: a few of them hundreds of metres away, so that the grid has too many cells
    for a table of them (kernels._DENSE) and the cells are found by binary search."""
    rng = np.random.default_rng(seed)
    n = 600
    r = np.exp(rng.normal(np.log(0.05), 0.8, n))
    x = rng.uniform(0.0, 4.0, (n, 2))
    if flung:
        x[:6] = [(500.0, 300.0), (500.1, 300.0), (-200.0, 0.0), (0.0, -150.0), (0, 0), (1, 1)]
    active = (rng.uniform(size=n) > 0.05).astype(np.uint8)
    cell = nb.cell_size(r)
    assert np.sum(2 * r > cell) > 30
    keys = nb.find_pairs(x, r, active, cell)
    np.testing.assert_array_equal(keys, ref.find_pairs(x, r, active))
    assert keys.size > 500 and np.unique(keys).size == keys.size


def test_search_of_a_crowded_block_overflowing_its_room_finds_the_brute_force_pairs():
    """Discs packed far closer than they touch (about 30 pairs per disc, beyond the room of
    4 per disc that each block of the parallel search starts with: kernels._ROOM): the
    blocks that overflow are searched again and no pair is lost or doubled."""
    rng = np.random.default_rng(5)
    n = 2 * nb._BLOCK + 40
    r = rng.uniform(0.08, 0.1, n)
    x = rng.uniform(0.0, 1.0, (n, 2))
    x[nb._BLOCK :, 0] += 5.0  # the first block crowded, the others sparse
    x[nb._BLOCK :] *= np.array([1.0, 4.0])
    active = np.ones(n, np.uint8)
    keys = nb.find_pairs(x, r, active, nb.cell_size(r))
    first = np.sum(keys // n < nb._BLOCK)
    assert first > 2 * nb._ROOM * nb._BLOCK  # the first block overflowed
    np.testing.assert_array_equal(keys, ref.find_pairs(x, r, active))


@pytest.mark.parametrize("bad", [np.nan, np.inf, 1e300])
def test_search_with_a_disc_flung_to_a_non_finite_position_finds_the_other_pairs(bad):
    """A blown-up disc (the system's check stops the run after the step) must not stop the
    search inside the compiled loop: the grid's cell count overflows, and the search falls
    back to the binary search; the finite discs' pairs are the brute-force twin's."""
    x, _, _, r, _, _, active, _ = _scene()
    x[20] = (bad, 0.5)
    keys = nb.find_pairs(x, r, active, nb.cell_size(r))
    np.testing.assert_array_equal(keys, ref.find_pairs(x, r, active))
    assert keys.size > 20


@pytest.mark.parametrize("wall", [False, True])
def test_energy_of_the_opened_contacts_agrees_with_the_numpy_twin(wall):
    """The tangential springs of the contacts that opened (in the old keys, not in the
    new; a merge of the two sorted lists) with two groups' k_t, against np.isin."""
    rng = np.random.default_rng(7)
    n, div = 300, (5 if wall else 300)
    old = np.unique(rng.integers(0, n * div, 400))
    keys = np.unique(np.concatenate([rng.choice(old, old.size * 3 // 4, replace=False),
                                     rng.integers(0, n * div, 100)]))  # fmt: skip
    xi = rng.normal(0.0, 1e-3, old.size)
    par = pair_table([ContactParams(kn=1e7), ContactParams(kn=2e6, kt_ratio=0.5)])
    group = rng.integers(0, 2, n)
    got = bond_loop.opened_energy(old, xi, keys, par, group, div, wall)
    want = ref.opened_energy(old, xi, keys, par, group, div, wall)
    assert np.sum(~np.isin(old, keys)) > 30
    assert got == pytest.approx(want, rel=1e-12)


THREADS_SCRIPT = """
import copy, json
import numba, numpy as np
from rockblast.dem import BondedDEMSystem, BondParams, ContactParams, DEMSystem, chain, discs

def grid(seed):
    rng = np.random.default_rng(seed)
    g = np.stack(np.meshgrid(np.arange(20), np.arange(20)), -1).reshape(-1, 2) * 0.02 + 0.05
    r = rng.uniform(0.0099, 0.01005, len(g))  # spacing 0.02: a third of the neighbours touch
    return discs(g, r, 2600.0, v=rng.normal(0.0, 0.02, g.shape))

box = chain([[0.0, 0.0], [0.5, 0.0], [0.5, 0.5], [0.0, 0.5], [0.0, 0.0]])
plain = DEMSystem(grid(0), ContactParams(kn=1e6, restitution=0.5, friction=0.5, rolling=0.1),
                  walls=box)
bp = BondParams(effective_modulus=1e8, stiffness_ratio=1.0, friction=0.5, bond_modulus=1e8,
                bond_stiffness_ratio=1.0, tensile_strength=1e5, cohesion=1e5,
                friction_angle=30.0, local_damping=0.1)
bonded = BondedDEMSystem(grid(1), bp, walls=box, check=False)
out = {}
for name, base in (("plain", plain), ("bonded", bonded)):
    res = []
    for nt in (1, 2, 3):
        numba.set_num_threads(nt)
        s = copy.deepcopy(base)
        dt = s.stable_dt()
        s.advance(300, dt)  # the compiled loop
        for _ in range(5):
            s.step(dt)  # the system's own path (kernels called from Python)
        res.append(s)
    a = res[0]
    keys = ("pairs", "pair_xi", "pair_mk", "wall_keys", "wall_xi", "fd", "td", "acc")
    same = [all(np.array_equal(getattr(a.state, k), getattr(b.state, k)) for k in "x v w".split())
            and all(np.array_equal(getattr(a, k), getattr(b, k)) for k in keys)
            and a.energies() == b.energies() for b in res[1:]]
    out[name] = {"same": same, "contacts": int(a.pairs.size), "n": a.state.n,
                 "broken": len(getattr(a, "breaks", {"i": []})["i"]),
                 "opened": int(np.setdiff1d(base.pairs, a.pairs).size)}
print(json.dumps(out))
"""


def test_results_do_not_depend_on_the_thread_count():
    """The contact forces are computed in parallel and summed serially in key order
    (rockblast.dem.kernels), the bonds likewise: a plain and a bonded DEM (contacts that
    form and open, bonds that break, walls) stepped at 1, 2 and 3 threads end bit for bit
    the same. In a process of its own with a pool of 3 threads (NUMBA_NUM_THREADS of the
    test run may be 1)."""
    env = dict(os.environ, NUMBA_NUM_THREADS="3")
    res = subprocess.run([sys.executable, "-c", THREADS_SCRIPT], capture_output=True, text=True,
                         timeout=300, env=env)  # fmt: skip
    assert res.returncode == 0, res.stderr[-2000:]
    out = json.loads(res.stdout.strip().splitlines()[-1])
    for name in ("plain", "bonded"):
        assert out[name]["same"] == [True, True], out
        assert out[name]["contacts"] > 30 and out[name]["opened"] > 100, out
    assert out["bonded"]["broken"] > 100, out
