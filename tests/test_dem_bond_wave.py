"""The P-wave speed of a packed, bonded sandstone bar (rockblast.dem.specimen) against
√(E/ρ) with E measured by a slow compression of the same bar (docs/dem.md)."""

import math
from dataclasses import replace

import numpy as np
import pytest

from conftest import BAR, packed_bar, sandstone_micro
from rockblast.dem import discs
from rockblast.dem.bonded import BondedDEMSystem, BondParams, Bonds

SAND = sandstone_micro()
W, H, R_MIN, R_MAX, RHO = BAR  # a bar 45 × 6 discs


def _copy(b):
    return Bonds(b.pair.copy(), b.force.copy(), b.geo.copy(), b.strength.copy())


@pytest.fixture(scope="module")
def bar():
    """The packed bar (conftest.packed_bar)."""
    return packed_bar()


def _driven(bar, alpha, driven_end):
    """The bar with its end groups (centres within 2 r_max of the ends) as platens: the
    ``driven_end`` ones heavy and undamped (moved at a set velocity), the others fixed
    (for the compression) or free."""
    x, r, bonds, _, _ = bar
    st = discs(x, r, RHO)
    left, right = x[:, 0] < x[:, 0].min() + 2 * R_MAX, x[:, 0] > x[:, 0].max() - 2 * R_MAX
    heavy = right if driven_end == "right" else left
    st.mass[heavy] *= 1e12
    st.inertia[heavy] *= 1e12
    st.rotates[heavy] = False
    if driven_end == "right":
        st.fixed[left] = True
    p = replace(BondParams(**SAND), local_damping=alpha)
    system = BondedDEMSystem(st, p, bonds=_copy(bonds), gravity=(0, 0), undamped=heavy)
    return system, st, left, right


def test_p_wave_speed_of_a_bonded_bar_matches_its_static_modulus(bar):
    x, _, _, dt, rho = bar
    # static: the right platen pushed in slowly (strain 2·10⁻⁴ over ≈ 20 transit times of
    # the bar, measured converged within 1 % of 25), the reaction on it σ = F/H
    system, st, left, right = _driven(bar, 0.7, "right")
    length = x[right, 0].mean() - x[left, 0].mean()
    speed = 2e-4 * length / (20 * length / 5000.0)
    st.v[right, 0] = -speed
    eps, sig = [], []
    while system.time < 20 * length / 5000.0:
        system.advance(25, dt)
        eps.append(speed * system.time / length)
        sig.append(float(np.sum(st.mass[right] * system.acc[right, 0])) / H)
    eps, sig = np.array(eps), np.array(sig)
    late = eps > 0.5 * eps[-1]
    modulus = np.polyfit(eps[late], sig[late], 1)[0]
    c_static = math.sqrt(modulus / rho)
    assert not system.breaks["i"] and 20e9 < modulus < 100e9
    # dynamic: a smooth velocity pulse sin²(πt/τ) from the left platen, τ = 10 µs (a
    # wavelength ≈ 20 discs: a step front runs at the speed of single chains instead,
    # 2r√((k_n + k̄nA)/m) ≈ 6800 m/s, +29 % measured); speed from the pulse's peak at ¼ and
    # ¾ of the bar, before the reflection from the free end comes back
    system, st, left, _ = _driven(bar, 0.0, "left")
    x0, span = x[:, 0].min(), x[:, 0].max() - x[:, 0].min()
    probes = [np.abs(x[:, 0] - (x0 + f * span)) < 1.5 * R_MAX for f in (0.25, 0.75)]
    tau, t, v = 10e-6, [], []
    while system.time < 1.2 * span / c_static + tau:
        now = system.time
        st.v[left, 0] = math.sin(math.pi * now / tau) ** 2 if now < tau else 0.0
        system.advance(2, dt)
        t.append(system.time)
        v.append([st.v[k, 0].mean() for k in probes])
    t, v = np.array(t), np.array(v)
    c_wave = 0.5 * span / (t[np.argmax(v[:, 1])] - t[np.argmax(v[:, 0])])
    assert c_wave == pytest.approx(c_static, rel=0.05)
