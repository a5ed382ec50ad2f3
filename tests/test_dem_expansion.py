"""Blast loading of a bonded specimen (rockblast.dem.expansion): the pressure histories,
the matched particle expansion and the boundary-disc pressure against P(t)·2πa·t, the
delay, the loads' work in the energy books and a bit-identical resume."""

import copy
import math
from dataclasses import replace

import numpy as np
import pytest

from conftest import sandstone_micro
from rockblast.dem.bonded import BondedDEMSystem, BondParams, Bonds
from rockblast.dem.expansion import (
    CosinePulse,
    HoleExpansion,
    HolePressure,
    Ramp,
    carve,
    pfc_increment,
    radial_force,
)
from rockblast.dem.specimen import pack
from rockblast.dem.state import discs
from rockblast.errors import InputError

SAND = sandstone_micro()
RHO, C, A = 2600.0, (0.2, 0.2), 0.07  # a 0.4 m square block, discs 12.5–20 mm, hole 7 cm


@pytest.fixture(scope="module")
def block():
    p = BondParams(**SAND)
    sp = pack(0.4, 0.4, 0.0125, 0.02, 0.16, RHO, p, seed=3, sigma0=1e6)
    return carve(sp.state, sp.bonds, C, A)


def _system(block, loads, alpha=0.0, time=0.0):
    rock, b, _, _ = block
    p = replace(BondParams(**SAND), local_damping=alpha)
    bonds = Bonds(b.pair.copy(), b.force.copy(), b.geo.copy(), b.strength.copy())
    st = discs(rock.x.copy(), rock.r, RHO)
    return BondedDEMSystem(st, p, bonds=bonds, gravity=(0, 0), loads=loads, time=time)


def test_cosine_pulse_and_ramp_follow_their_formulas():
    h = CosinePulse(4e9, 10e-3)
    assert h(0.0) == 0.0 and h(5e-3) == pytest.approx(4e9, rel=1e-15)
    assert h(2.5e-3) == pytest.approx(2e9, rel=1e-12)  # (Pm/2)(1 − cos π/2)
    assert h(10e-3) == pytest.approx(0.0, abs=1e-3) and h(12e-3) == 0.0 and h(-1e-9) == 0.0
    assert Ramp(1e6, 2.0)(1.0) == 5e5 and Ramp(1e6, 2.0)(9.0) == 1e6
    with pytest.raises(InputError, match="period"):
        CosinePulse(4e9, 0.0)


def test_the_root_of_the_piecewise_linear_expansion_force():
    """HoleExpansion.solve against a bisection of kn Σ max(δ − g, 0) c."""
    rng = np.random.default_rng(0)
    g, c = rng.uniform(-1e-4, 3e-3, 300), rng.uniform(0.2, 1.0, 300)
    load = HoleExpansion(C, A, Ramp(1.0, 1.0), [[0.2, 0.2]], [0.01])
    for target in (1e3, 1e6, 4e8):
        d = load.solve(g, c, 5e10, target)
        lo, hi = -1.0, 1.0
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if 5e10 * np.sum(np.maximum(mid - g, 0) * c) < target else (lo, mid)
        assert d == pytest.approx(lo, rel=1e-9, abs=1e-15)


def _brute_radial(load, x, r, kn):
    """Σ k_n (r_b + δ + r_j − d) n·e_r over every overlapping blast–rock pair (loops)."""
    total = 0.0
    for xb, rb in zip(load.blast_x, load.blast_r, strict=True):
        for xj, rj in zip(x, r, strict=True):
            d = math.dist(xb, xj)
            over = rb + load.delta + rj - d
            if over > 0:
                n = (xj - xb) / d
                er = (xj - load.center) / math.dist(xj, load.center)
                total += kn * over * float(n @ er)
    return total


def test_matched_expansion_puts_p_times_the_hole_perimeter_on_the_rock(block):
    """At several times of a 20 MPa cosine pulse the rock discs feel Σ F·e_r = P·2πa·t
    (to round-off), recomputed pair by pair from the blast particles' grown radii; the
    loads enter the force phase (Σ m a = Σ F_load: bonds and contacts cancel in pairs),
    and their work closes the energy books."""
    _, _, bx, br = block
    load = HoleExpansion(C, A, CosinePulse(20e6, 2e-4), bx, br)
    system = _system(block, [load])
    e0 = system.energies()["total"]
    dt = system.stable_dt()
    for t_check in (2.5e-5, 5e-5, 1e-4):
        system.advance(int(round((t_check - system.time) / dt)), dt)
        s, f = system.state, system._load_f[0]
        target = load.target(system.time)
        assert target > 1e5
        assert radial_force(C, s.x, f) == pytest.approx(target, rel=1e-9)
        assert _brute_radial(load, s.x, s.r, system.params.kn) == pytest.approx(target, rel=1e-9)
        ma = np.sum(s.mass[:, None] * system.acc, axis=0)
        assert np.allclose(ma, f.sum(axis=0), atol=1e-8 * target)
    en = system.energies()
    assert -en["loads"] > 100.0  # J/m put in by the hole
    assert en["total"] - e0 == pytest.approx(0.0, abs=0.01 * -en["loads"])


def test_pfc_rule_and_boundary_pressure_against_the_perimeter_force(block):
    """The boundary-disc pressure gives P·2πa·t within 2 % (each ray's force projected on
    e_r of the disc it meets: measured −0.7 %); the published expansion rule δ = 2πr0P/k_n
    is not matched (+139 % on this packing, measured) and is checked only against its
    formula."""
    rock, _, bx, br = block
    hp = HolePressure(C, A, Ramp(10e6, 1e-4))
    system = _system(block, [hp])
    system.advance(40, system.stable_dt())
    total = radial_force(C, system.state.x, system._load_f[0])
    assert total == pytest.approx(hp.target(system.time), rel=0.02)
    assert np.all(hp.owners(system.state.x, system.state.r) >= 0)  # the wall is closed
    assert pfc_increment(0.01, 4e9, 51e9) == pytest.approx(2 * math.pi * 0.01 * 4e9 / 51e9)


def test_a_delay_shifts_the_history_exactly(block):
    """P_delayed(t) = P(t − Δt); a hole delayed by Δt on a clock started at Δt retraces the
    undelayed one (to the round-off of t − Δt on the shifted clock); before Δt a delayed
    hole leaves the rock bit for bit as if unloaded."""
    _, _, bx, br = block
    hist, delay = CosinePulse(20e6, 1e-4), 3.7e-5

    def run(d, t0, n=60):
        system = _system(block, [HoleExpansion(C, A, hist, bx, br, delay=d)], time=t0)
        dt = system.stable_dt()
        system.advance(n, dt)
        return system.state.x.copy(), system.state.v.copy(), dt

    late = HoleExpansion(C, A, hist, bx, br, delay=delay)
    for t in (0.0, 1e-5, delay, 6e-5, 1.2e-4, 2e-4):
        assert late.pressure(t) == (hist(t - delay) if t >= delay else 0.0)
    x0, v0, dt = run(0.0, 0.0)
    x1, v1, _ = run(delay, delay)
    assert np.allclose(x0, x1, rtol=0, atol=1e-12) and np.abs(v0).max() > 0.1
    assert np.allclose(v0, v1, rtol=0, atol=1e-9 * np.abs(v0).max())
    n_before = int(delay / dt) - 1
    free = _system(block, [])
    free.advance(n_before, dt)
    xd, _, _ = run(delay, 0.0, n_before)
    assert n_before > 10 and np.array_equal(xd, free.state.x)


def test_resume_with_a_load_is_bit_identical(block):
    _, _, bx, br = block
    system = _system(block, [HoleExpansion(C, A, CosinePulse(20e6, 1e-4), bx, br)], alpha=0.7)
    dt = system.stable_dt()
    system.advance(30, dt)
    saved = copy.deepcopy(system.get_state())
    system.advance(30, dt)
    x_end, work = system.state.x.copy(), system.load_work.copy()
    other = _system(block, [HoleExpansion(C, A, CosinePulse(20e6, 1e-4), bx, br)], alpha=0.7)
    other.set_state(saved)
    other.advance(30, dt)
    assert np.array_equal(other.state.x, x_end) and np.array_equal(other.load_work, work)


def test_bad_hole_input_is_named():
    with pytest.raises(InputError, match="delay"):
        HolePressure(C, A, Ramp(1.0, 1.0), delay=-1.0)
    with pytest.raises(InputError, match="mode"):
        HoleExpansion(C, A, Ramp(1.0, 1.0), [[0, 0]], [0.01], mode="other")
    with pytest.raises(InputError, match="history"):
        HolePressure(C, A, 5.0)
