"""Parallel bonds (rockblast.dem.bond, dem.bonded) against closed forms: a bonded pair
broken in tension, shear and bending at the strengths P&C's stresses give, the energy
books of a vibrating bonded block, the kernels against their NumPy twins."""

import math

import numpy as np
import pytest

from conftest import sandstone_micro
from rockblast.dem import bond, discs
from rockblast.dem import bond_kernels as nb
from rockblast.dem import reference as ref
from rockblast.dem.bonded import BondedDEMSystem, BondParams, make_bonds
from rockblast.errors import InputError

RHO, R = 2600.0, 0.01
# sandstone_bonded's micro-parameters (Cui et al. 2023), no local damping
SAND = sandstone_micro()
HEAVY = 1e12  # mass and inertia factor of a disc that is driven at a set velocity


def _driven_pair(v=(0.0, 0.0), w=(0.0, 0.0), **over):
    """Two touching discs; both so heavy that the bond cannot slow them: their velocities
    ``v`` (of disc 1, disc 0 at rest) and spins ``w`` are imposed. dt from the real mass."""
    p = BondParams(**{**SAND, "local_damping": 0.0, **over})
    rot = [w[0] != 0.0, w[1] != 0.0]
    light = BondedDEMSystem(discs([[0, 0], [2 * R, 0]], R, RHO, rotates=rot), p, gravity=(0, 0))
    st = discs([[0, 0], [2 * R, 0]], R, RHO, rotates=rot)
    st.mass[:] *= HEAVY
    st.inertia[:] *= HEAVY
    st.v[1] = v
    st.w[:] = w
    return BondedDEMSystem(st, p, gravity=(0.0, 0.0)), light.stable_dt(), p


def _run_to_break(system, dt, max_steps=200_000):
    for _ in range(max_steps):
        system.step(dt)
        if system.bonds.n == 0:
            return {k: v[0] for k, v in system.breaks.items()}
    raise AssertionError("the bond did not break")


def test_pair_pulled_apart_breaks_at_tensile_strength_times_area():
    speed = 1e-2
    system, dt, p = _driven_pair(v=(speed, 0.0))
    area = 2 * R  # λ̄ = 1, t = 1
    rec = _run_to_break(system, dt)
    step = p.bond_modulus / (2 * R) * area * speed * dt  # the force added in one step
    assert rec["kind"] == "tension"
    assert p.tensile_strength * area <= rec["fn"] <= p.tensile_strength * area + step
    assert step < 1e-3 * p.tensile_strength * area  # so the break force is exact to 1e-3
    assert rec["time"] == pytest.approx(p.tensile_strength * area / (step / dt), rel=1e-3)


@pytest.mark.parametrize("phi", [0.0, 65.0])
def test_pair_in_shear_breaks_at_cohesion_less_friction_times_tension(phi):
    speed = 0.1
    system, dt, p = _driven_pair(v=(0.0, speed), friction_angle=phi)
    area = 2 * R
    rec = _run_to_break(system, dt)
    step = p.bond_modulus / (2 * R) * area * speed * dt
    assert rec["kind"] == "shear"
    # sliding sideways opens the bond by s²/2L: a small tension σ lowers c̄ − σ tan φ̄
    limit = area * (p.cohesion - rec["fn"] / area * math.tan(math.radians(phi)))
    assert limit <= abs(rec["fs"]) <= limit + step
    assert abs(rec["fs"]) == pytest.approx(p.cohesion * area, rel=1e-3 if phi == 0 else 0.02)
    assert rec["mb"] == 0.0


def test_pair_bent_breaks_when_the_moment_reaches_tensile_strength_section_modulus():
    # opposite spins: the contact points move together (no shear), pure relative rotation
    spin = 1.0
    system, dt, p = _driven_pair(w=(spin, -spin))
    rbar = R
    inertia = 2.0 / 3.0 * rbar**3
    rec = _run_to_break(system, dt)
    step = p.bond_modulus / (2 * R) * inertia * 2 * spin * dt
    m_break = p.tensile_strength * inertia / rbar  # σ̄max = |M̄| R̄ / I
    assert rec["kind"] == "tension"
    assert m_break <= abs(rec["mb"]) <= m_break + step + 1e-9 * m_break
    assert abs(rec["fs"]) < 1e-9 * p.cohesion * 2 * R


def _block(nx=7, ny=6, seed=0):
    """A triangular lattice of touching discs, bonded to all six neighbours."""
    pts = [(2 * R * i + R * (j % 2), math.sqrt(3) * R * j) for j in range(ny) for i in range(nx)]
    rng = np.random.default_rng(seed)
    return discs(np.array(pts), R, RHO, v=rng.normal(0, 0.05, (len(pts), 2)))


def _energy_drift(fac, steps=1500):
    st = _block()
    st.w[:] = np.random.default_rng(1).normal(0, 5.0, st.n)
    system = BondedDEMSystem(st, BondParams(**{**SAND, "local_damping": 0.0}), gravity=(0, 0))
    assert system.bonds.n == 6 * 6 + 5 * 13  # every lattice neighbour: rows, between rows
    e0 = system.energies()["total"]
    dt = fac * system.stable_dt()
    worst, seen = 0.0, {"bond": 0.0, "stored": 0.0, "friction": 0.0}
    for _ in range(int(steps / fac)):
        system.step(dt)
        en = system.energies()
        worst = max(worst, abs(en["total"] - e0) / e0)
        seen = {k: max(v, en[k] / e0) for k, v in seen.items()}
    assert not system.breaks["i"]
    return worst, seen


def test_vibrating_bonded_block_without_damping_closes_its_energy_books():
    # no damping: kinetic ↔ bond and contact springs, and the contacts' friction; the books
    # close up to the leapfrog's own O(dt²) energy error (measured 1.1 % at the default dt)
    worst, seen = _energy_drift(1.0)
    assert seen["bond"] > 0.3 and seen["stored"] > 0.01 and seen["friction"] > 0.5
    assert worst < 0.015
    half, _ = _energy_drift(0.5)
    assert half < 0.3 * worst  # second order: a quarter of it


def test_local_damping_is_booked_and_brings_the_block_to_rest():
    st = _block()
    system = BondedDEMSystem(st, BondParams(**SAND), gravity=(0.0, 0.0))
    e0 = system.energies()["total"]
    dt = system.stable_dt()
    for _ in range(1500):
        system.step(dt)
    en = system.energies()
    assert en["kinetic"] + en["bond"] + en["stored"] < 0.05 * e0
    assert en["damping"] > 0.9 * e0
    assert en["total"] == pytest.approx(e0, rel=0.02)  # the leapfrog's O(dt²), as above


def test_bond_kernels_agree_with_the_numpy_twins():
    rng = np.random.default_rng(4)
    st = _block(9, 8)
    n = st.n
    x = st.x + rng.normal(0, 1e-4 * R, (n, 2))
    v, w = rng.normal(0, 1.0, (n, 2)), rng.normal(0, 50.0, n)
    r = st.r * rng.uniform(0.9, 1.1, n)
    p = BondParams(**SAND)
    keys = ref.find_pairs(x, r * 1.2, np.ones(n, np.uint8))
    bonds = make_bonds(r, np.column_stack([keys // n, keys % n]), p)
    pair = bonds.pair
    force = rng.normal(0, 1.0, (len(pair), 3)) * [3e5, 3e6, 1e3]  # some past the strength
    geo, strength = bonds.geo, bonds.strength
    dt = 1e-6
    f, tq, en = np.zeros((n, 2)), np.zeros(n), np.zeros(2)
    fb = force.copy()
    state = nb.bond_forces(x, v, w, r, pair, fb, geo, strength, dt, f, tq, en)
    f2, tq2, fb2, state2, en2 = ref.bond_forces(x, v, w, r, pair, force, geo, strength, dt)
    assert {0, 1, 2} <= set(state.tolist())  # intact, tension and shear all present
    np.testing.assert_array_equal(state, state2)
    for got, want in ((f, f2), (tq, tq2), (fb, fb2), (en, en2)):
        np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-11 * np.abs(want).max())
    moving = rng.uniform(size=n) > 0.2
    rot = rng.uniform(size=n) > 0.2
    fd, td = np.zeros((n, 2)), np.zeros(n)
    g = np.array([0.0, -9.81])
    f3, tq3 = f.copy(), tq.copy()
    nb.local_damping_forces(f3, tq3, v, w, st.mass, moving, rot, g, 0.7, fd, td)
    fd2, td2 = ref.local_damping_forces(f, tq, v, w, st.mass, moving, rot, g, 0.7)
    np.testing.assert_allclose(fd, fd2, rtol=1e-13)
    np.testing.assert_allclose(td, td2, rtol=1e-13)
    np.testing.assert_allclose(f3 - f, fd2, rtol=1e-13)


def test_bond_laws_match_their_formulas():
    rbar, area, inertia = bond.bond_geometry(0.02, 0.01, 0.5, 2.0)
    assert (rbar, area, inertia) == pytest.approx((0.005, 0.02, 2.0 / 3.0 * 0.005**3 * 2.0))
    assert bond.bond_stiffness(3e9, 0.02, 0.01, 2.0) == pytest.approx((1e11, 5e10))
    # a bond at its tensile limit by bending alone, and shear below the limit
    smax, tmax, sig = bond.bond_stresses(0.0, 1.0, 1.0 * inertia / rbar * 30e6, rbar, area, inertia)
    assert smax == pytest.approx(30e6) and sig == 0.0
    assert bond.bond_state(smax, tmax, sig, 30e6, 1e6, 0.5) == bond.TENSION
    assert bond.bond_state(0.0, 1.1e6, 0.0, 30e6, 1e6, 0.5) == bond.SHEAR
    assert bond.bond_state(-1e6, 1.1e6, -1e6, 30e6, 1e6, 0.5) == bond.INTACT  # compression
    assert bond.local_damping(-3.0, 2.0, 0.7) == pytest.approx(-2.1)  # against v, not F


@pytest.mark.parametrize(
    ("field", "value"),
    [("tensile_strength", -1.0), ("friction_angle", 95.0), ("local_damping", 1.0)],
)
def test_bad_bond_parameters_name_the_field(field, value):
    with pytest.raises(InputError, match=field):
        BondParams(**{**SAND, field: value})


def test_bonded_system_resumes_bit_identically():
    def make():
        st = _block(5, 4)
        return BondedDEMSystem(st, BondParams(**{**SAND, "tensile_strength": 1e5}))

    a = make()
    dt = a.stable_dt()
    a.advance(300, dt)
    saved = a.get_state()
    a.advance(300, dt)
    b = make()
    b.set_state(saved)
    b.advance(300, dt)
    assert len(a.breaks["i"]) > 0  # weak bonds break under gravity's shock
    assert np.array_equal(a.state.x, b.state.x) and a.energies() == b.energies()
    assert a.breaks == b.breaks


def test_compiled_bonded_loop_matches_stepping_the_system():
    from rockblast.ballistics import GroundProfile
    from rockblast.dem import ground

    def make():
        st = _block(6, 5)
        st.v[:, 1] -= 0.5  # falling onto the ground: some of the weakened bonds break
        st.x[:, 1] += 1.001 * R
        p = BondParams(**{**SAND, "tensile_strength": 5e5, "cohesion": 1e6})
        return BondedDEMSystem(st, p, walls=ground(GroundProfile.flat(0.0)))

    a, b = make(), make()
    dt = a.stable_dt()
    touched = 0
    for _ in range(800):
        a.step(dt)
        touched += a.wall_keys.size
    b.advance(800, dt)
    assert 0 < len(a.breaks["i"]) < 30 and touched > 0
    assert b.breaks["kind"] == a.breaks["kind"] and b.breaks["i"] == a.breaks["i"]
    np.testing.assert_allclose(b.breaks["time"], a.breaks["time"], rtol=1e-12)
    for k in ("x", "v", "w", "theta"):
        np.testing.assert_allclose(getattr(b.state, k), getattr(a.state, k), rtol=1e-9, atol=1e-12)
    for k, val in a.energies().items():
        assert b.energies()[k] == pytest.approx(val, rel=1e-8, abs=1e-9 * a.energies()["total"])


@pytest.mark.parametrize("e", [1.0, 0.5])
def test_two_disc_normal_impact_duration_and_restitution(e):
    # the bonded rock's contact (k_n = E* t, no dashpot: e = 1), and with a dashpot e = 0.5
    from rockblast.dem import ContactParams, DEMSystem
    from rockblast.dem.contact import contact_time, damping_from_restitution

    kn = BondParams(**SAND).contact().kn
    st = discs([[0.0, 0.0], [2 * R + 1e-6, 0.0]], R, RHO, v=[[0.5, 0.0], [-0.5, 0.0]])
    system = DEMSystem(st, ContactParams(kn=kn, restitution=e, friction=0.5), gravity=(0, 0))
    m_eff = 0.5 * st.mass[0]
    t_c = contact_time(m_eff, kn, damping_from_restitution(e, m_eff, kn))
    dt = t_c / 200
    start = end = None
    while end is None:
        system.step(dt)
        if system.pairs.size and start is None:
            start = system.time
        if start is not None and not system.pairs.size:
            end = system.time
    assert end - start == pytest.approx(t_c, abs=1.01 * dt)  # to the step
    assert (st.v[1, 0] - st.v[0, 0]) / 1.0 == pytest.approx(e, rel=0.01)


@pytest.mark.parametrize("name", ["sandstone_bonded", "limestone_bonded"])
def test_library_bonded_rocks_feed_the_dem_and_are_refused_as_sph_continua(name):
    from rockblast.materials.library import get_material
    from rockblast.materials.table import MaterialTable

    mat = get_material(name)
    p = BondParams.from_micro(mat.bonded)
    assert p.bond_modulus == mat.bonded.bond_modulus and p.local_damping == 0.7
    with pytest.raises(InputError, match="material") as err:
        MaterialTable([get_material("air"), mat])  # what an SPH or FEM region builds
    assert err.value.value == name
