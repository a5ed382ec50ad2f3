"""Fragment identification on particle sets with known clusters; Numba twins against the
k-d tree / label-propagation references; energy partition of hand-computed small sets."""

import math

import numpy as np
import pytest

from rockblast.analysis.energy import (
    dissipated_energy,
    energy_partition,
    kinetic_energy,
    per_particle,
    strain_energy,
)
from rockblast.analysis.fragments import (
    components,
    components_reference,
    identify_fragments,
    in_situ,
    pairs_grid,
    pairs_reference,
)

DX = 0.1


def lattice(nx, ny, origin=(0.0, 0.0), dx=DX):
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    return np.stack([i.ravel(), j.ravel()], axis=1) * dx + np.asarray(origin)


def lexsorted(p):
    return p[np.lexsort((p[:, 1], p[:, 0]))]


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_grid_pairs_and_union_find_match_references(dim):
    rng = np.random.default_rng(dim)
    n = 2000
    x = rng.uniform(0, 10, (n, dim))
    reach = rng.uniform(0.3, 0.9, n) * (1 if dim > 1 else 0.1)
    active = rng.random(n) < 0.8
    a, b = pairs_grid(x, reach, active), pairs_reference(x, reach, active)
    assert b.shape[0] > n / 4
    assert np.array_equal(lexsorted(a), b)
    d = np.linalg.norm(x[b[:, 0]] - x[b[:, 1]], axis=1)  # the rule itself, checked directly
    assert np.all(d < 0.5 * (reach[b[:, 0]] + reach[b[:, 1]]))
    assert np.all(active[b])
    la, lb = components(n, a), components_reference(n, b)
    assert np.array_equal(la, lb)
    # every pair joins one component; components are numbered by their smallest member
    assert np.all(la[b[:, 0]] == la[b[:, 1]])
    first = np.array([np.flatnonzero(la == k)[0] for k in range(la.max() + 1)])
    assert np.all(np.diff(first) > 0)


def test_separated_lattices_are_separate_fragments():
    blocks = [lattice(5, 4), lattice(3, 3, (1.0, 0.0)), lattice(6, 2, (0.0, 1.0))]
    x = np.vstack(blocks)
    mass = np.full(len(x), 2.0)
    v = np.vstack(
        [np.tile([1.0, 0.0], (20, 1)), np.tile([0.0, 3.0], (9, 1)), np.tile([-2.0, 1.0], (12, 1))]
    )
    f = identify_fragments(x, v, mass, 2000.0, spacing=DX)
    assert f.n == 3
    assert list(f.count) == [20, 9, 12]
    assert np.allclose(f.mass, [40, 18, 24])
    for k, blk in enumerate(blocks):
        assert np.allclose(f.centroid[k], blk.mean(axis=0))
    assert np.allclose(f.velocity, [[1, 0], [0, 3], [-2, 1]])
    assert np.allclose(f.volume, np.array([20, 9, 12]) * 2.0 / 2000.0)
    assert np.allclose(f.size, np.sqrt(4 * f.volume / np.pi))
    assert not f.fine.any()
    g = identify_fragments(x, v, mass, 2000.0, spacing=DX, method="reference")
    assert np.array_equal(f.label, g.label)


def test_line_of_damaged_particles_cuts_the_lattice():
    x = lattice(11, 6)
    damage = np.where(np.isclose(x[:, 0], 0.5), 1.0, 0.2)
    ids = 1000 + np.arange(len(x))
    f = identify_fragments(x, np.zeros_like(x), 1.0, 1.0, damage, spacing=DX, ids=ids)
    big = np.flatnonzero(f.count > 1)
    assert sorted(f.count[big]) == [30, 30]
    assert f.fine.sum() == 6 and np.all(f.count[f.fine] == 1)
    left = big[np.argmin(f.centroid[big, 0])]
    assert set(f.members(left)) == set(ids[x[:, 0] < 0.45])
    # D_c above the damage of the line: one block again
    f1 = identify_fragments(
        x, np.zeros_like(x), 1.0, 1.0, damage, spacing=DX, damage_threshold=1.01
    )
    assert f1.n == 1
    # particles outside the rock mask belong to no fragment
    rock = x[:, 1] > 0.05
    f2 = identify_fragments(x, np.zeros_like(x), 1.0, 1.0, spacing=DX, mask=rock)
    assert np.all(f2.label[~rock] == -1) and f2.count.sum() == rock.sum()


def test_graded_spacing_bonds_across_the_interface():
    fine = lattice(10, 10, dx=0.01)
    coarse = lattice(5, 5, origin=(0.105, 0.0), dx=0.02)  # 0.015 from the fine block
    x = np.vstack([fine, coarse])
    s = np.r_[np.full(100, 0.01), np.full(25, 0.02)]
    f = identify_fragments(x, np.zeros_like(x), 1.0, 1.0, spacing=s)
    assert f.n == 1  # 0.015 < 1.5 (0.01 + 0.02)/2
    x[100:, 0] += 0.01  # gap 0.025 > 0.0225
    assert identify_fragments(x, np.zeros_like(x), 1.0, 1.0, spacing=s).n == 2


def test_rotating_rigid_block_2d_spin():
    x = lattice(7, 4, (3.0, 1.0))
    m = np.linspace(1.0, 2.0, len(x))  # uneven masses: centroid is mass-weighted
    c = (m @ x) / m.sum()
    w, vc = 2.5, np.array([4.0, -1.0])
    r = x - c
    v = vc + w * np.stack([-r[:, 1], r[:, 0]], axis=1)
    f = identify_fragments(x, v, m, 2500.0, spacing=DX)
    assert f.n == 1
    assert f.centroid[0] == pytest.approx(c)
    assert f.velocity[0] == pytest.approx(vc)
    assert f.omega[0] == pytest.approx(w, rel=1e-12)


def test_rotating_rigid_block_3d_spin_and_size():
    i, j, k = np.meshgrid(np.arange(4), np.arange(3), np.arange(5), indexing="ij")
    x = np.stack([i.ravel(), j.ravel(), k.ravel()], axis=1) * DX
    w, vc = np.array([0.5, -2.0, 1.5]), np.array([1.0, 2.0, 3.0])
    v = vc + np.cross(w, x - x.mean(axis=0))
    rho = 2700.0
    m = rho * DX**3
    f = identify_fragments(x, v, m, rho, spacing=DX)
    assert f.n == 1
    assert f.omega[0] == pytest.approx(w, rel=1e-10)
    assert f.velocity[0] == pytest.approx(vc)
    assert f.size[0] == pytest.approx((6 * 60 * DX**3 / math.pi) ** (1 / 3))


def test_numba_and_reference_identify_the_same_fragments():
    rng = np.random.default_rng(11)
    x = lattice(40, 30) + rng.normal(0, 0.01, (1200, 2))
    damage = rng.random(1200) ** 4
    v = rng.normal(size=(1200, 2))
    a = identify_fragments(x, v, 1.0, 2.0, damage, spacing=DX, damage_threshold=0.5)
    b = identify_fragments(
        x, v, 1.0, 2.0, damage, spacing=DX, damage_threshold=0.5, method="reference"
    )
    assert a.n > 5 and np.array_equal(a.label, b.label)
    assert np.allclose(a.omega, b.omega) and np.allclose(a.velocity, b.velocity)
    assert a.mass.sum() == pytest.approx(1200.0)  # every rock particle in one fragment


# --------------------------------------------------------------------------- energy
def test_energy_of_a_hand_computed_set():
    m = np.array([2.0, 3.0])
    v = np.array([[3.0, 4.0], [0.0, -2.0]])
    assert kinetic_energy(m, v) == pytest.approx(0.5 * 2 * 25 + 0.5 * 3 * 4)  # 31
    rho = np.array([2000.0, 1000.0])
    p = np.array([1e6, -2e6])
    S = np.zeros((2, 6))
    S[0, :3] = [2e6, -1e6, -1e6]  # S:S = 6e12
    S[1, 3] = 1e6  # S:S = 2e12 (two off-diagonal entries)
    K, G = 10e9, 5e9
    # (m/ρ): 1e-3 and 3e-3; p²/2K: 50 and 200; S:S/4G: 300 and 100
    hand = 1e-3 * (50 + 300) + 3e-3 * (200 + 100)
    assert strain_energy(m, rho, p, S, K, G) == pytest.approx(hand)
    mat = np.array([4, 7])
    assert per_particle(mat, {4: K, 7: 0.0}).tolist() == [K, 0.0]
    # G = 0 on the second particle (a fluid): no deviatoric part there
    assert strain_energy(m, rho, p, S, K, per_particle(mat, {4: G})) == pytest.approx(
        1e-3 * 350 + 3e-3 * 200
    )
    part = energy_partition(100.0, m, v, rho, p, S, K, G, e=np.array([1.0, 2.0]))
    assert part["internal_J"] == pytest.approx(8.0)
    assert part["dissipated_J"] == pytest.approx(100 - 31 - hand - 8)
    assert dissipated_energy(10.0, 3.0, 2.0, 1.0) == 4.0
    assert sum(
        part[f"{k}_fraction"] for k in ("kinetic", "strain", "internal", "dissipated")
    ) == pytest.approx(1.0)


def test_in_situ_rock_touches_the_far_edges_or_is_oversize():
    """A bench block joined to the back edge (x = 0) is in situ; blocks broken off in front
    are not, unless larger than the oversize limit; the bottom edge counts as well."""
    bench = lattice(10, 8)  # x 0..0.9, y 0..0.7: touches the back and bottom edges
    loose = lattice(3, 3, (1.5, 0.3))  # broken off, 0.5 m in front of the bench
    big = lattice(6, 6, (2.5, 0.3))  # broken off but 0.68 m across
    floor = lattice(3, 2, (1.5, 0.0))  # broken off, resting on the bottom edge
    x0 = np.vstack([bench, loose, big, floor])
    mass = np.full(len(x0), 2000.0 * DX**2)  # m/rho = the cell area
    f = identify_fragments(x0, np.zeros_like(x0), mass, 2000.0, spacing=DX)
    assert list(f.count) == [80, 9, 36, 6]
    edges = [(0, -1), (1, -1)]
    assert list(in_situ(f, x0, DX, edges)) == [True, False, False, True]
    # back edge only: the block on the floor is broken rock
    assert list(in_situ(f, x0, DX, [(0, -1)])) == [True, False, False, False]
    # oversize: sizes are 1.01, 0.34, 0.68, 0.28 m (equivalent diameters); 0.5 m limit
    assert np.allclose(f.size, [1.009, 0.339, 0.677, 0.276], atol=1e-3)
    assert list(in_situ(f, x0, DX, [(0, -1)], oversize=0.5)) == [True, False, True, False]
    # the rule reads pre-blast positions: moved fragments keep their verdict
    moved = x0 + np.where(f.label[:, None] == 0, 0.0, 3.0)
    g = identify_fragments(moved, np.zeros_like(x0), mass, 2000.0, spacing=DX)
    assert list(in_situ(g, x0, DX, edges)) == [True, False, False, True]
