"""The uniaxial driver (rockblast.dem.material_test) on a regular triangular lattice of
bonded discs with central springs only, whose modulus and Poisson ratio are known."""

import math

import numpy as np
import pytest

from rockblast.dem import discs
from rockblast.dem.bonded import BondParams, bond_pairs, make_bonds
from rockblast.dem.material_test import uniaxial
from rockblast.dem.specimen import Specimen

R, RHO, E_BAR = 1e-3, 2600.0, 42e9


def _lattice(nx=8, ny=24):
    pts = [(2 * R * i + R * (j % 2), math.sqrt(3) * R * j) for j in range(ny) for i in range(nx)]
    # k̄s ≈ 0 (k̄* = 10⁶), strong bonds, contacts ~ 0 (E* = 1 kPa, or the neighbours squeezed
    # together by the lateral contraction would stiffen it): a central-force elastic lattice
    p = BondParams(
        effective_modulus=1e3, stiffness_ratio=1.0, friction=0.0, bond_modulus=E_BAR,
        bond_stiffness_ratio=1e6, tensile_strength=1e12, cohesion=1e12, friction_angle=0.0,
    )  # fmt: skip
    st = discs(np.array(pts), R, RHO)
    bonds = make_bonds(st.r, bond_pairs(st.x, st.r), p)
    return Specimen(st, bonds, 2 * R * nx, math.sqrt(3) * R * ny, 0.0, 0, 0, 0.0), p


def test_uniaxial_tension_of_a_central_force_lattice_gives_its_modulus_and_poisson_ratio():
    # triangular lattice of springs k = k̄nA = Ē t: E = 2k/(√3 t), ν = 1/3 (e.g.
    # Ostoja-Starzewski 2002, "Lattice models in micromechanics", Appl. Mech. Rev. 55:35–60);
    spec, p = _lattice()
    res = uniaxial(spec, p, tension=True, max_strain=1e-3)
    assert res.breaks_tension == res.breaks_shear == 0
    # measured −2.7 % and ν = 0.375: a strip 8 discs wide, 24 high, whose ragged free sides
    # (edge discs with 3–4 bonds) and platen grip make it differ from the infinite lattice
    assert res.modulus == pytest.approx(2 * E_BAR / math.sqrt(3), rel=0.05)
    assert res.poisson == pytest.approx(1.0 / 3.0, abs=0.06)
