"""Viscous (Lysmer) boundary of the DEM (rockblast.dem.viscous): a smooth P-pulse in a
bonded sandstone bar is reflected by a free end and taken by dashpots at a viscous end;
the dashpots' energy is booked."""

import math
from dataclasses import replace

import numpy as np
import pytest

from conftest import BAR, packed_bar, sandstone_micro
from rockblast.dem import discs
from rockblast.dem.bonded import BondedDEMSystem, BondParams, Bonds
from rockblast.dem.viscous import ConstantForces, ViscousBoundary, outer_discs, wave_speeds
from rockblast.errors import InputError

SAND = sandstone_micro()
W, H, R_MIN, R_MAX, RHO = BAR  # a bar 45 × 6 discs
TAU = 10e-6  # the pulse sin²(πt/τ): a wavelength ≈ 20 discs


def _copy(b):
    return Bonds(b.pair.copy(), b.force.copy(), b.geo.copy(), b.strength.copy())


@pytest.fixture(scope="module")
def bar():
    """The packed bar (conftest.packed_bar)."""
    return packed_bar()


def _pulse(bar, cp=None):
    """The left end (discs within 2 r_max) driven with sin²(πt/τ) m/s for τ, then held;
    the right end free, or dashpots with impedance ρ c_p (c_s = c_p/1.6) on its outer
    discs. Mean x-velocity at ¼ and ½ of the bar until 62 µs (before the second
    reflection, off the held end, reaches the middle)."""
    x, r, bonds, dt, rho = bar
    st = discs(x.copy(), r, RHO)
    left = x[:, 0] < x[:, 0].min() + 2 * R_MAX
    st.mass[left] *= 1e12
    st.inertia[left] *= 1e12
    st.rotates[left] = False
    loads = []
    if cp is not None:
        idx, n, length = outer_discs(x, r, sides=("right",))
        loads = [ViscousBoundary(idx, n, rho, cp, cp / 1.6, length=length)]
    p = replace(BondParams(**SAND), local_damping=0.0)
    system = BondedDEMSystem(st, p, bonds=_copy(bonds), gravity=(0, 0), undamped=left,
                             loads=loads)  # fmt: skip
    x0, span = x[:, 0].min(), x[:, 0].max() - x[:, 0].min()
    probes = [np.abs(x[:, 0] - (x0 + f * span)) < 1.5 * R_MAX for f in (0.25, 0.5)]
    e0, e_tau, t, v = system.energies()["total"], None, [], []
    while system.time < 62e-6:
        now = system.time
        st.v[left, 0] = math.sin(math.pi * now / TAU) ** 2 if now < TAU else 0.0
        if now >= TAU and e_tau is None:  # the driven end at rest: no more work put in
            e_tau = system.energies()["total"]
        system.advance(2, dt)
        t.append(system.time)
        v.append([st.v[k, 0].mean() for k in probes])
    t, v = np.array(t), np.array(v)
    c = 0.25 * span / (t[np.argmax(v[:, 1])] - t[np.argmax(v[:, 0])])
    k = int(np.argmax(v[:, 1]))
    # the reflection passes the middle 2(span/2)/c after the incident peak
    late = (t > t[k] + 1.2 * TAU) & (t < t[k] + span / c + 1.2 * TAU)
    reflected = float(np.abs(v[late, 1]).max()) / v[k, 1]
    return c, reflected, e_tau - e0, system


def test_viscous_end_absorbs_what_a_free_end_reflects(bar):
    """Free end: the pulse comes back to the middle with 83 % of its peak velocity (the
    rest spread by the bar's dispersion over its extra path; measured). Dashpots with c_p
    the bar's measured wave speed (5300 m/s, √(E/ρ) of a narrow bar): 15 % (measured),
    asserted < 25 % and < 0.3 × the free end's. By 62 µs the dashpots took ≥ 60 % of the
    pulse's energy (measured 75 %) and the books close to 0.1 % of it (measured 0.009 %)."""
    c, free, _, _ = _pulse(bar)
    assert 4000 < c < 6500 and free > 0.7
    _, visc, e_pulse, system = _pulse(bar, cp=c)
    assert visc < 0.25 and visc < 0.3 * free
    en = system.energies()
    absorbed = en["loads"]  # minus the dashpots' work on the discs
    assert absorbed > 0.6 * e_pulse
    # after τ nothing is put in: kinetic + springs + bonds + slip + dashpots stay constant
    assert abs(en["total"] - (e_pulse + _start(bar))) < 1e-3 * e_pulse


def _start(bar):
    """The books' total of the bar at rest (its bonds' and contacts' locked-in energy)."""
    x, r, bonds, _, _ = bar
    p = replace(BondParams(**SAND), local_damping=0.0)
    return BondedDEMSystem(discs(x.copy(), r, RHO), p, bonds=_copy(bonds),
                           gravity=(0, 0)).energies()["total"]  # fmt: skip


def test_dashpot_force_follows_lysmer():
    """F = −ρ c_p ξ u̇_n L t n − ρ c_s η u̇_s L t on one disc (L = 2r by default)."""

    class One:
        state = discs([[0.0, 0.0]], [0.01], 2500.0)

    load = ViscousBoundary([0], [[0.6, 0.8]], 2000.0, 4000.0, 2500.0, thickness=0.5, xi=0.9,
                           eta=1.1)  # fmt: skip
    out = np.zeros((1, 2))
    v = np.array([[1.0, -2.0]])
    load.apply(One, 0.0, v, out)
    n = np.array([0.6, 0.8])
    vn = float(v[0] @ n)
    expect = -2000 * 4000 * 0.9 * vn * 0.02 * 0.5 * n - 2000 * 2500 * 1.1 * 0.02 * 0.5 * (
        v[0] - vn * n
    )
    assert np.allclose(out[0], expect, rtol=1e-14)


def test_wave_speeds_and_outer_discs():
    cp, cs = wave_speeds(10e9, 0.25, 2500.0)
    assert cp == pytest.approx(math.sqrt(10e9 / (0.9375 * 2500.0)))
    assert cs == pytest.approx(math.sqrt(10e9 / (2.5 * 2500.0)))
    assert wave_speeds(10e9, 0.25, 2500.0, medium="bar")[0] == pytest.approx(2000.0)
    # a 3 × 2 grid of unit discs: 2 on each vertical side, 3 on each horizontal one
    x = np.array([[i * 2.0, j * 2.0] for j in range(2) for i in range(3)])
    idx, n, length = outer_discs(x, np.ones(6))
    assert sorted(idx[n[:, 0] < 0]) == [0, 3] and sorted(idx[n[:, 1] > 0]) == [3, 4, 5]
    assert np.sum(length[n[:, 1] > 0]) == pytest.approx(6.0)  # the top side's extent
    with pytest.raises(InputError, match="poisson"):
        wave_speeds(10e9, 0.6, 2500.0)
    with pytest.raises(InputError, match="normal"):
        ViscousBoundary([0], [[1.0, 1.0]], 2500.0, 4000.0, 2500.0)
    assert ConstantForces([0, 0], [[1.0, 0.0], [0.0, 2.0]]).force.shape == (2, 2)
