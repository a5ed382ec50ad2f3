"""Servo walls (rockblast.dem.servo) bring a packed, bonded sandstone specimen to 5 MPa;
the measuring-circle stress (rockblast.dem.measure) agrees with the walls' forces."""

import numpy as np
import pytest

from conftest import sandstone_micro
from rockblast.dem.bonded import BondedDEMSystem, BondParams
from rockblast.dem.measure import average_stress, contact_forces, radial_hoop
from rockblast.dem.servo import ServoBox, settle
from rockblast.dem.specimen import pack
from rockblast.dem.state import discs
from rockblast.errors import InputError

SAND = sandstone_micro()
W, RHO, TARGET = 0.4, 2600.0, 5e6


@pytest.fixture(scope="module")
def settled():
    p = BondParams(**SAND)
    sp = pack(W, W, 0.0125, 0.02, 0.16, RHO, p, seed=3, sigma0=1e6)
    servo = ServoBox((0.0, W, 0.0, W), TARGET, p.contact().kn)
    st = discs(sp.state.x.copy(), sp.state.r, RHO)
    system = BondedDEMSystem(st, p, bonds=sp.bonds, gravity=(0, 0), loads=[servo])
    steps = settle(system, servo)
    return system, servo, steps


def test_servo_walls_hold_the_target_stress(settled):
    """Settled (kinetic energy < 10⁻³ of the strain energy) every wall is within 2 % of
    5 MPa, and stays there 2000 steps later (measured: within 10⁻⁵ after 200 steps)."""
    system, servo, steps = settled
    assert steps <= 4000
    assert np.allclose(servo.sigma, TARGET, rtol=0.02)
    system.advance(2000, system.stable_dt())
    assert np.allclose(servo.sigma, TARGET, rtol=0.02)
    assert not system.breaks["i"]  # 5 MPa is far below the bonds' strength


def test_contact_stress_balances_the_wall_forces(settled):
    """In equilibrium Σ_c F_c ⊗ (x_i − x_j) over contacts and bonds equals −Σ F_w ⊗ x of
    the walls' forces at the disc centres (each disc balanced): an independent check of
    measure.contact_forces' signs, shear forces included; and a circle well inside reads
    the target within 25 % (measured 5.8/5.0 MPa in a 0.12 m circle of ≈ 150 discs: the
    scatter of a small packing)."""
    system, servo, _ = settled
    i, j, f, _ = contact_forces(system)
    x = system.state.x
    inner = np.einsum("ka,kb->ab", f, x[i] - x[j])
    idx, fw = servo.reaction(x, system.state.r)
    outer = -np.einsum("ka,kb->ab", fw, x[idx])
    assert np.allclose(inner, outer, rtol=0, atol=1e-6 * np.abs(outer).max())
    sig = average_stress(system, (W / 2, W / 2), 0.12)
    assert np.allclose(np.diag(sig), TARGET, rtol=0.25)
    sr, st = radial_hoop(sig, (W / 2, W / 2), (W / 2 + 0.1, W / 2))
    assert (sr, st) == pytest.approx((sig[0, 0], sig[1, 1]))


def test_bad_servo_input_is_named():
    with pytest.raises(InputError, match="box"):
        ServoBox((1.0, 0.0, 0.0, 1.0), TARGET, 1e9)
    with pytest.raises(InputError, match="alpha"):
        ServoBox((0.0, 1.0, 0.0, 1.0), TARGET, 1e9, alpha=1.5)
