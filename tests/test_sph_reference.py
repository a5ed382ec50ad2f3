"""The compiled kernels, neighbour search and interaction loop against plain NumPy."""

import numpy as np
import pytest

from rockblast.materials.tensors import positive_part_scaled
from rockblast.sph import interactions, kernels, neighbours
from rockblast.sph.reference import artificial_stress_numpy, rates_numpy


@pytest.mark.parametrize("kid", [kernels.CUBIC, kernels.WENDLAND_C2])
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_kernel_normalised_and_twins_agree(kid, dim):
    # ∫W dV = 1 by quadrature in spherical shells (independent of the σ_d table)
    r = np.linspace(0.0, 2.0, 20001)
    w, dw = kernels.kernel_numpy(kid, dim, r, 1.0)
    shell = {1: 2.0, 2: 2 * np.pi * r, 3: 4 * np.pi * r**2}[dim]
    assert np.trapezoid(w * shell, r) == pytest.approx(1.0, rel=1e-6)
    # dW/dr against a central difference of W
    num = np.gradient(w, r)
    assert np.allclose(dw[1:-1], num[1:-1], atol=1e-3 * abs(dw).max())
    q = np.random.default_rng(1).uniform(0, 2.5, 50)
    ref = kernels.shape_numpy(kid, dim, q)
    got = np.array([kernels.shape(kid, dim, qi) for qi in q]).T
    assert np.allclose(got, ref, rtol=1e-14, atol=0)


def _random_set(dim, n, seed=0):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0, 1.0, (n, dim))
    h = rng.uniform(0.12, 0.2, n) if dim < 3 else rng.uniform(0.25, 0.35, n)
    return rng, x, h


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_neighbour_lists_match_brute_force(dim):
    rng, x, h = _random_set(dim, 150, seed=dim)
    sym_on = np.array([[True, True], [dim > 1, False], [False, False]])
    sym_c = np.array([[0.0, 1.0], [0.0, 0.0], [0.0, 0.0]])
    origin, size, ncell = neighbours.grid_for(x, 2 * h.max())
    cells = neighbours.cell_index(x, origin, size, ncell)
    order, start = neighbours.counting_sort(cells, int(np.prod(ncell)))
    xs, hs = x[order], h[order]
    off, idx = neighbours.build_lists(xs, hs, 0.0, origin, size, ncell, start, sym_on, sym_c)
    n = len(x)
    got = {(a, int(b) % n, int(b) // n) for a in range(n) for b in idx[off[a] : off[a + 1]]}
    assert got == neighbours.pairs_numpy(xs, hs, sym_on, sym_c)


def _compiled_rates(
    dim,
    kid,
    x,
    v,
    acc0,
    mass,
    rho,
    c,
    h,
    mat,
    sig,
    rs,
    av,
    winv,
    hd,
    one_sided,
    sym_on=None,
    sym_c=None,
    sgn=None,
    ring=False,
):
    """The two compiled passes as the solver calls them (lists built at x, kinematics at
    x − hd·v, stress forces at x with the predicted velocity), back in input order:
    (acc, de_av, de_as, strain rate, spin, xsph). The Verlet skin covers the hd·v shifts."""
    n = len(x)
    skin = 2.0 * hd * float(np.abs(v).max()) * 1.01
    origin, size, ncell = neighbours.grid_for(x, 2 * h.max() + skin)
    cells = neighbours.cell_index(x, origin, size, ncell)
    order, start = neighbours.counting_sort(cells, int(np.prod(ncell)))
    xs_, vs, as_, ms, rhos, cs, hs, mats, sigs, rss = (
        a[order] for a in (x, v, acc0, mass, rho, c, h, mat, sig, rs)
    )
    off, idx = neighbours.build_lists(xs_, hs, skin, origin, size, ncell, start, sym_on, sym_c)
    if sym_on is not None:
        assert np.any(idx >= n)  # mirror images are in the lists
    z = np.zeros
    rate, spin, acc_av, de_av, xsph, vpred = (
        z((n, 6)),
        z((n, 3)),
        z((n, dim)),
        z(n),
        z((n, dim)),
        z((n, dim)),
    )
    sym_c = z((3, 2)) if sym_c is None else sym_c
    sgn = np.ones((64, 6)) if sgn is None else sgn
    dimtag, sd, vols = z((1,) * dim), kernels.sigma(kid, dim), ms / rhos
    interactions.kinematics(
        dimtag,
        hd,
        xs_,
        vs,
        as_,
        ms,
        rhos,
        vols,
        cs,
        hs,
        mats,
        off,
        idx,
        sym_c,
        kid,
        sd,
        av,
        0.5,
        one_sided,
        rate,
        spin,
        acc_av,
        de_av,
        xsph,
        vpred,
    )
    acc, de_as = z((n, dim)), z(n)
    interactions.stress_forces(
        dimtag,
        xs_,
        vpred,
        vols,
        rhos,
        hs,
        mats,
        sigs,
        rss,
        acc_av,
        off,
        idx,
        sym_c,
        sgn,
        kid,
        sd,
        True,
        4,
        winv,
        one_sided,
        acc,
        de_as,
        ring,
    )
    inv = np.argsort(order)
    return tuple(o[inv] for o in (acc, de_av, de_as, rate, spin, xsph))


def _assert_rates_agree(got, ref, groups):
    """Compiled (got) against NumPy (ref) to 1e-10 relative; the absolute floor is taken per
    group (material), so the large accelerations of a light material cannot hide errors
    in a heavy one."""
    acc, de_av, de_as, rate, spin, xsph = got
    acc_r, lvel, de_av_r, de_as_r, xs_r = ref
    dsym = 0.5 * (lvel + lvel.transpose(0, 2, 1))
    wsk = 0.5 * (lvel - lvel.transpose(0, 2, 1))
    rate_r = np.stack(
        [dsym[:, 0, 0], dsym[:, 1, 1], dsym[:, 2, 2], dsym[:, 0, 1], dsym[:, 1, 2], dsym[:, 2, 0]],
        axis=1,
    )
    spin_r = np.stack([wsk[:, 0, 1], wsk[:, 1, 2], wsk[:, 2, 0]], axis=1)
    pairs = {
        "acc": (acc, acc_r),
        "de_av": (de_av, de_av_r),
        "de_as": (de_as, de_as_r),
        "xsph": (xsph, xs_r),
        "rate": (rate, rate_r),
        "spin": (spin, spin_r),
    }
    for name, (a, b) in pairs.items():
        for g in np.unique(groups):
            sel = groups == g
            assert np.allclose(a[sel], b[sel], rtol=1e-10, atol=1e-10 * np.abs(b[sel]).max()), (
                f"{name}, group {g}"
            )


def _fields(dim, n, seed, rho_ranges=((800, 3000), (800, 3000)), eps=(0.3, 0.0)):
    rng, x, h = _random_set(dim, n, seed=seed)
    v = rng.normal(0, 1.0, (n, dim))
    mass = rng.uniform(0.5, 2.0, n)
    u = rng.uniform(0.0, 1.0, n)
    c = rng.uniform(100, 500, n)
    mat = rng.integers(0, 2, n).astype(np.int32)
    lo, hi = np.array(rho_ranges).T
    rho = lo[mat] + (hi[mat] - lo[mat]) * u
    sig = rng.normal(0, 1e5, (n, 6))
    if dim < 3:
        sig[:, 4:] = 0.0
    e = np.where(mat == 0, eps[0], eps[1])
    return rng, x, h, v, mass, rho, c, mat, sig, e


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("kid", [kernels.CUBIC, kernels.WENDLAND_C2])
def test_rates_match_all_pairs_reference(dim, kid):
    n = 120
    rng, x, h, v, mass, rho, c, mat, sig, eps = _fields(dim, n, 10 + dim)
    rs = artificial_stress_numpy(sig, eps)
    rs_c = np.zeros((n, 6))
    for a in range(n):
        if eps[a] > 0:
            positive_part_scaled(sig[a], eps[a], rs_c[a])
    assert np.allclose(rs_c, rs, rtol=1e-10, atol=1e-10 * abs(rs).max())
    av = np.array([[1.0, 1.0], [1.0, 2.0]])
    winv = 1.0 / kernels.shape_numpy(kid, dim, 1 / 1.3)[0]
    ref = rates_numpy(
        dim, x, v, mass, rho, c, h, mat, sig, rs, kid, av, 4, winv, 0.5, one_sided=1e300
    )
    got = _compiled_rates(
        dim, kid, x, v, np.zeros((n, dim)), mass, rho, c, h, mat, sig, rs, av, winv, 0.0, 1e300
    )
    _assert_rates_agree(got, ref, np.zeros(n))


# Two materials (0 heavy, 1 light): (ρ range of 0, ρ range of 1, one_sided ratio).
INTERFACES = {
    # cross-material ratios 5…150: pairs on both sides of the threshold 10; light–light
    # ratios up to 20, which stay symmetric (same material)
    "one_sided": ((2000.0, 3000.0), (20.0, 400.0), 10.0),
    # the same densities with the ratio out of reach: every pair symmetric
    "one_sided_off": ((2000.0, 3000.0), (20.0, 400.0), 1e300),
    # a mild interface, ratios 1.3…7.5 < 10: symmetric pairs at the default ratio
    "mild": ((2000.0, 3000.0), (400.0, 1500.0), 10.0),
}


@pytest.mark.parametrize("hd", [0.0, 0.02])
@pytest.mark.parametrize("case", sorted(INTERFACES))
@pytest.mark.parametrize("dim", [2, 3])
def test_rates_across_interfaces_and_mid_step_match_reference(dim, case, hd):
    """Two-material interfaces (one-sided above the density ratio, symmetric below it or
    with the ratio set to 1e300) and hd ≠ 0 (kinematics at x − hd·v, viscous heating and
    artificial-stress work with v + hd·a): compiled passes against the all-pairs twin."""
    n, kid = 120, kernels.WENDLAND_C2
    rho_heavy, rho_light, ratio = INTERFACES[case]
    rng, x, h, v, mass, rho, c, mat, sig, eps = _fields(
        dim, n, 50 + dim, (rho_heavy, rho_light), eps=(0.3, 0.2)
    )
    acc0 = rng.normal(0, 20.0, (n, dim))  # hd·a comparable to v
    rs = artificial_stress_numpy(sig, eps)
    av = np.array([[1.0, 1.0], [0.5, 2.0]])
    winv = 1.0 / kernels.shape_numpy(kid, dim, 1 / 1.3)[0]

    # the case exercises what it names: cross pairs in reach, one-sided or not
    r = np.linalg.norm(x[:, None] - x[None, :], axis=-1)
    near = r < h[:, None] + h[None, :]
    cross = mat[:, None] != mat[None, :]
    jump = np.maximum(rho[:, None] / rho[None, :], rho[None, :] / rho[:, None])
    assert np.any(near & cross & (jump <= ratio))
    assert np.any(near & cross & (jump > ratio)) == (case == "one_sided")
    # same-material pairs with a jump above 10, which must stay symmetric
    assert np.any(near & ~cross & (jump > 10)) == (case != "mild")

    ref = rates_numpy(
        dim,
        x,
        v,
        mass,
        rho,
        c,
        h,
        mat,
        sig,
        rs,
        kid,
        av,
        4,
        winv,
        0.5,
        hd=hd,
        acc=acc0,
        one_sided=ratio,
    )
    got = _compiled_rates(dim, kid, x, v, acc0, mass, rho, c, h, mat, sig, rs, av, winv, hd, ratio)
    _assert_rates_agree(got, ref, mat)


def test_ring_interface_pairs_match_reference():
    """Axisymmetric one-sided pairs (``ring``: the fluxes r·σ, the lighter particle's
    stress at both rings, (r_a + r_b)σ_light): compiled against the all-pairs twin, 2D,
    r = x > 0; and they differ from the plain 2σ_light pairs."""
    dim, n, kid = 2, 120, kernels.WENDLAND_C2
    rho_heavy, rho_light, ratio = INTERFACES["one_sided"]
    rng, x, h, v, mass, rho, c, mat, sig, eps = _fields(
        dim, n, 77, (rho_heavy, rho_light), eps=(0.3, 0.2)
    )
    x[:, 0] += 0.05  # r > 0
    acc0 = rng.normal(0, 20.0, (n, dim))
    rs = artificial_stress_numpy(sig, eps)
    av = np.array([[1.0, 1.0], [0.5, 2.0]])
    winv = 1.0 / kernels.shape_numpy(kid, dim, 1 / 1.3)[0]
    args = (dim, x, v, mass, rho, c, h, mat, sig, rs, kid, av, 4, winv, 0.5)
    ref = rates_numpy(*args, hd=0.02, acc=acc0, one_sided=ratio, ring=True)
    plain = rates_numpy(*args, hd=0.02, acc=acc0, one_sided=ratio)
    assert not np.allclose(ref[0], plain[0], rtol=1e-6)
    got = _compiled_rates(
        dim, kid, x, v, acc0, mass, rho, c, h, mat, sig, rs, av, winv, 0.02, ratio, ring=True
    )
    _assert_rates_agree(got, ref, mat)


@pytest.mark.parametrize("dim", [2, 3])
def test_rates_with_mirror_planes_match_explicit_images(dim):
    """Symmetry planes at x = 0 and y = 0: the compiled passes, which reflect neighbours on
    the fly (codes ≥ N, stress signs of solver.mirror_signs), against the all-pairs NumPy
    twin given the mirror images as real particles (positions and normal velocities
    reflected, the stress tensor R σ R). A consistency check of the mirror bookkeeping."""
    from rockblast.sph.solver import mirror_signs

    n, kid = 80, kernels.CUBIC
    rng, x, h, v, mass, rho, c, mat, sig, eps = _fields(dim, n, 30 + dim)
    rs = artificial_stress_numpy(sig, eps)
    av = np.array([[1.0, 1.0], [1.0, 2.0]])
    winv = 1.0 / kernels.shape_numpy(kid, dim, 1 / 1.3)[0]
    sgn = mirror_signs()
    # images through x = 0 (code 1), y = 0 (code 4) and both (code 5)
    blocks = [(0, np.ones(dim))]
    for code, axes in ((1, [0]), (4, [1]), (5, [0, 1])):
        f = np.ones(dim)
        f[axes] = -1.0
        blocks.append((code, f))
    xa = np.vstack([x * f for _, f in blocks])
    va = np.vstack([v * f for _, f in blocks])
    siga = np.vstack([sig * sgn[m] for m, _ in blocks])
    rsa = np.vstack([rs * sgn[m] for m, _ in blocks])
    rep = lambda a: np.concatenate([a] * len(blocks))
    ref = rates_numpy(
        dim,
        xa,
        va,
        rep(mass),
        rep(rho),
        rep(c),
        rep(h),
        rep(mat),
        siga,
        rsa,
        kid,
        av,
        4,
        winv,
        0.5,
        one_sided=1e300,
    )
    ref = tuple(r[:n] for r in ref)

    sym_on = np.array([[True, False], [True, False], [False, False]])
    got = _compiled_rates(
        dim,
        kid,
        x,
        v,
        np.zeros((n, dim)),
        mass,
        rho,
        c,
        h,
        mat,
        sig,
        rs,
        av,
        winv,
        0.0,
        1e300,
        sym_on,
        np.zeros((3, 2)),
        sgn,
    )
    _assert_rates_agree(got, ref, np.zeros(n))
