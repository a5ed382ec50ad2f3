"""A bonded chain of discs as a cantilever: its first period against Euler–Bernoulli beam
theory with the bond's bending stiffness E I = Ē (2/3) R̄³ t (docs/dem.md)."""

import math

import numpy as np
import pytest

from conftest import sandstone_micro
from rockblast.dem import discs
from rockblast.dem.bonded import BondedDEMSystem, BondParams, make_bonds

R, RHO, E_BAR = 0.01, 2600.0, 42e9
SAND = sandstone_micro(bond_modulus=E_BAR, local_damping=0.0)
BETA_L = 1.8751040687  # first root of cos βL cosh βL = −1 (clamped–free beam)


def _mode(xi):
    """First cantilever mode shape φ(ξ) and dφ/dξ, ξ = x/L (e.g. Timoshenko, Young &
    Weaver, Vibration Problems in Engineering, §5.3)."""
    sg = (math.cosh(BETA_L) + math.cos(BETA_L)) / (math.sinh(BETA_L) + math.sin(BETA_L))
    b = BETA_L * xi
    phi = np.cosh(b) - np.cos(b) - sg * (np.sinh(b) - np.sin(b))
    dphi = BETA_L * (np.sinh(b) + np.sin(b) - sg * (np.cosh(b) - np.cos(b)))
    return phi, dphi


def _tip_period(n, gap=1e-4, periods=2.0, amp=1e-3):
    """Disc 0 clamped (fixed: no translation, no rotation), discs 1..n free, bonded in a
    line with a gap of 10⁻⁴ r (no contacts); started with the first mode's velocity.
    Returns (measured period, beam length L, EI, mass per length, contacts seen)."""
    s = 2 * R * (1 + gap)
    st = discs(np.column_stack([np.arange(n + 1) * s, np.zeros(n + 1)]), R, RHO)
    st.fixed[0] = True
    p = BondParams(**SAND)
    # the continuum spans from the clamped disc's centre (zero deflection and slope) to the
    # free edge of the tip disc: the n joints' compliance and the n discs' mass
    length = (n + 0.5) * s
    phi, dphi = _mode(np.arange(n + 1) * s / length)
    st.v[1:, 1] = amp * phi[1:]
    st.w[1:] = amp * dphi[1:] / length
    pairs = np.column_stack([np.arange(n), np.arange(1, n + 1)])
    system = BondedDEMSystem(st, p, bonds=make_bonds(st.r, pairs, p), gravity=(0.0, 0.0))
    # a rotational joint k̄n I over a segment s: EI = (Ē/2r) I s
    ei = E_BAR / (2 * R) * (2.0 / 3.0) * R**3 * s
    mu = st.mass[1] / s
    period = 2 * math.pi / (BETA_L**2 * math.sqrt(ei / (mu * length**4)))
    dt = system.stable_dt()
    t, y, contacts = [], [], 0
    while system.time < periods * period:
        system.advance(25, dt)
        t.append(system.time)
        y.append(st.x[-1, 1])
        contacts += system.pairs.size
    t, y = np.array(t), np.array(y)
    k = np.flatnonzero(np.sign(y[1:]) != np.sign(y[:-1]))
    zero = t[k] - y[k] * (t[k + 1] - t[k]) / (y[k + 1] - y[k])  # crossings, interpolated
    assert len(zero) >= 3
    return 2 * float(np.mean(np.diff(zero))), period, contacts


def test_bonded_cantilever_first_period_matches_euler_bernoulli():
    # 20 discs: lumping is O(1/n²) (0.005 % measured), shear and rotary inertia (Timoshenko)
    # O((r/L)²) ≈ 6e-4; the tolerance 0.5 % is ten times the larger
    measured, theory, contacts = _tip_period(20)
    assert contacts == 0
    assert measured == pytest.approx(theory, rel=5e-3)
