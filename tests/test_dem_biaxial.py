"""The biaxial driver (rockblast.dem.biaxial) on a regular triangular lattice of bonded
discs with central springs only. The reference is the exact static stiffness of the same
spring network, solved as a linear system (top and bottom rows held at a set approach,
free to slide, the sides free: σ3 held constant adds no incremental traction). Its
modulus is not the infinite lattice's 2k/(√3 t) (k = k̄nA; e.g. Ostoja-Starzewski 2002,
Appl. Mech. Rev. 55:35–60): a strip 8 discs wide with free, ragged sides is 8.6 % softer
over its effective width (44.3 against 48.5 GPa), 14 % over the walls' width, which is
what a first check against the infinite lattice mistook for a driver error."""

import math

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spl

from rockblast.dem import discs
from rockblast.dem.biaxial import biaxial, enclosing_box, friction_angle
from rockblast.dem.bonded import BondedDEMSystem, BondParams, bond_pairs, make_bonds
from rockblast.dem.servo import ServoBox
from rockblast.errors import InputError

R, RHO, E_BAR = 1e-3, 2600.0, 42e9


def _lattice(nx=8, ny=24):
    # odd rows one disc shorter: every even row touches both side walls, symmetrically
    pts = [
        (2 * R * i + R * (j % 2), math.sqrt(3) * R * j)
        for j in range(ny)
        for i in range(nx - j % 2)
    ]
    p = BondParams(
        effective_modulus=1e3, stiffness_ratio=1.0, friction=0.0, bond_modulus=E_BAR,
        bond_stiffness_ratio=1e6, tensile_strength=1e12, cohesion=1e12, friction_angle=0.0,
    )  # fmt: skip
    st = discs(np.array(pts), R, RHO)
    return st, make_bonds(st.r, bond_pairs(st.x, st.r), p), p


def _network_modulus(x, bonds, width, delta=1e-7):
    """Axial stiffness of the bond network (central springs k = k̄n·A, no contacts) as
    σ/ε over ``width``: the top row moved down by ``delta``, top and bottom rows free
    along x (frictionless platens), one bottom disc pinned in x, every other disc free."""
    n = len(x)
    rows, cols, vals = [], [], []
    for (a, b), k in zip(bonds.pair, bonds.geo[:, 0] * bonds.geo[:, 2], strict=True):
        e = (x[b] - x[a]) / np.linalg.norm(x[b] - x[a])
        K = k * np.outer(e, e)
        for i, j, sgn in ((a, a, 1.0), (b, b, 1.0), (a, b, -1.0), (b, a, -1.0)):
            for r in range(2):
                for c in range(2):
                    rows.append(2 * i + r)
                    cols.append(2 * j + c)
                    vals.append(sgn * K[r, c])
    Kg = sp.csr_matrix((vals, (rows, cols)), shape=(2 * n, 2 * n))
    y = x[:, 1]
    bot, top = np.flatnonzero(y < y.min() + 1e-9), np.flatnonzero(y > y.max() - 1e-9)
    fixed = np.zeros(2 * n, bool)
    fixed[2 * bot + 1] = fixed[2 * top + 1] = fixed[2 * bot[0]] = True
    u = np.zeros(2 * n)
    u[2 * top + 1] = -delta
    free = ~fixed
    u[free] = spl.spsolve(Kg[free][:, free].tocsc(), -Kg[free][:, fixed] @ u[fixed])
    force = -(Kg @ u)[2 * top + 1].sum()
    return force / width / (delta / (y.max() - y.min()))


@pytest.mark.parametrize("sigma3", [2e6, pytest.param(20e6, marks=pytest.mark.validation)])
def test_confined_lattice_stiffens_as_its_network_with_sigma3_held(sigma3):
    st, bonds, p = _lattice()
    kw = float(bonds.geo[0, 0] * bonds.geo[0, 2])  # walls as stiff as a bond
    box = enclosing_box(st.x, st.r)
    reference = _network_modulus(st.x.copy(), bonds, box[1] - box[0])
    servo = ServoBox(box, sigma3, kw, max_speed=1.0)
    system = BondedDEMSystem(st, p, bonds=bonds, gravity=(0, 0), loads=[servo])
    cp = math.sqrt(E_BAR / RHO)
    res = biaxial(system, servo, rate=1e-4 / (10 * 0.05 / cp), max_strain=5e-4, chunk=50)
    # measured −0.5 % at σ3 = 2 MPa: the driver reads the network's own stiffness
    assert res.modulus == pytest.approx(reference, rel=0.02)
    assert reference < 0.9 * 2 * E_BAR / math.sqrt(3)  # the strip is no infinite lattice
    assert res.confinement_error < 0.01
    assert system.breaks["kind"] == []


def test_friction_angle_and_bad_servo():
    assert friction_angle(3.0, 1.0) == pytest.approx(30.0)
    st, bonds, p = _lattice(4, 6)
    servo = ServoBox(enclosing_box(st.x, st.r), 1e6, 1e6)
    with pytest.raises(InputError, match="speed"):
        servo.drive((2, 3), float("nan"))
    lone = BondedDEMSystem(st, p, bonds=bonds, gravity=(0, 0))
    with pytest.raises(InputError, match="servo"):
        biaxial(lone, servo, rate=1.0)
