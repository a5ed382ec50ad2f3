"""Viscous (non-reflecting) boundary on the outer discs of a DEM model, and constant forces
that hold a boundary in place (loads of rockblast.dem.system; docs/dem.md, "Blast
loading").

Lysmer & Kuhlemeyer (1969), "Finite dynamic model for infinite media", J. Eng. Mech. Div.
ASCE 95:859–877: dashpots with the impedances ρc_p and ρc_s absorb a plane wave meeting
the boundary at normal incidence. On a boundary disc of radius r, the length 2r of the
boundary it stands for and thickness t (PFC's form, used by Cui et al. 2023, Front. Earth
Sci. 10:1036339):

    F_n = −2ρ c_p ξ u̇_n r t,   F_s = −2ρ c_s η u̇_s r t

u̇_n, u̇_s the disc's velocity along the outward normal and the boundary; ξ, η correction
factors (1 for Lysmer's ideal). ``length`` replaces 2r where the discs' diameters do not
tile the boundary (:func:`outer_discs` gives each side's discs lengths that sum to the
side: ASSUMED, the impedance per unit boundary length is then ρc exactly).

Wave speeds from the assembly's macroscopic E, ν (a uniaxial or biaxial test of the bonded
specimen, rockblast.dem.material_test) and its bulk density ρ = Σm/(area·t) (pores
included): :func:`wave_speeds`. A 2D disc assembly is a plane medium: c_p = √(E/((1 −
ν²)ρ)), c_s = √(E/(2(1 + ν)ρ)) (2D elasticity with the plane moduli the 2D test measures;
ASSUMED plane stress form, the form a 2D test's E, ν enter); in a bar narrower than a
wavelength the P-wave runs at √(E/ρ) (``medium="bar"``).
"""

from __future__ import annotations

import math

import numpy as np

from rockblast.errors import InputError


def wave_speeds(modulus, poisson, density, medium="plane"):
    """(c_p, c_s) of the assembly (module docstring)."""
    for name, val in (("modulus", modulus), ("density", density)):
        if not (math.isfinite(val) and val > 0):
            raise InputError(name, val, "must be positive")
    if not (0.0 <= poisson < 0.5):
        raise InputError("poisson", poisson, "must be in [0, 0.5)")
    if medium not in ("plane", "bar"):
        raise InputError("medium", medium, 'must be "plane" or "bar"')
    cp2 = modulus / density if medium == "bar" else modulus / ((1.0 - poisson**2) * density)
    return math.sqrt(cp2), math.sqrt(modulus / (2.0 * (1.0 + poisson) * density))


SIDES = {"left": (0, -1.0), "right": (0, 1.0), "bottom": (1, -1.0), "top": (1, 1.0)}


def outer_discs(x, r, sides=("left", "right", "bottom", "top"), reach=0.5):
    """The outer discs of a packing: per side, the discs whose edge x ± r lies within
    ``reach`` × their radius of the packing's extreme edge there. Returns (index, normal,
    length): a disc on two sides (a corner) appears once per side; ``length`` is 2r
    scaled per side so that it sums to the side's extent (module docstring)."""
    x, r = np.asarray(x, float), np.asarray(r, float)
    idx, nor, length = [], [], []
    for side in sides:
        if side not in SIDES:
            raise InputError("sides", side, f"must be among {sorted(SIDES)}")
        axis, sign = SIDES[side]
        edge = x[:, axis] + sign * r
        extreme = edge.max() if sign > 0 else edge.min()
        on = np.flatnonzero(sign * (edge - extreme) > -reach * r)
        other = 1 - axis
        extent = (x[:, other] + r).max() - (x[:, other] - r).min()
        n = np.zeros((on.size, 2))
        n[:, axis] = sign
        idx.append(on)
        nor.append(n)
        length.append(2.0 * r[on] * extent / np.sum(2.0 * r[on]))
    return np.concatenate(idx), np.vstack(nor), np.concatenate(length)


class ViscousBoundary:
    """Dashpots on the discs ``index`` (repeats allowed: a corner disc on two sides) with
    outward unit ``normal`` (k, 2) and boundary ``length`` (default 2r of each disc, taken
    when first applied); ``density`` ρ (bulk), ``cp``, ``cs`` (m/s); ``xi``, ``eta`` the
    correction factors; ``thickness`` t. The energy the dashpots took is minus the work
    the system books for this load (``system.load_work``)."""

    book = "boundary"  # the energy books' entry of its work (rockblast.simulation.books)

    def __init__(self, index, normal, density, cp, cs, length=None, thickness=1.0, xi=1.0,
                 eta=1.0):  # fmt: skip
        self.index = np.asarray(index, np.int64).ravel()
        self.normal = np.asarray(normal, float).reshape(self.index.size, 2)
        nn = np.hypot(self.normal[:, 0], self.normal[:, 1])
        if not np.allclose(nn, 1.0):
            raise InputError("normal", "not unit", "the boundary normals must be unit vectors")
        for name, val in (("density", density), ("cp", cp), ("cs", cs), ("thickness", thickness)):
            if not (math.isfinite(val) and val > 0):
                raise InputError(name, val, "must be positive")
        for name, val in (("xi", xi), ("eta", eta)):
            if not (math.isfinite(val) and val >= 0):
                raise InputError(name, val, "must be ≥ 0")
        self.length = None if length is None else np.asarray(length, float).ravel()
        # impedance × area per disc, normal and tangential (N s/m)
        self._zn = float(density * cp * xi * thickness)
        self._zs = float(density * cs * eta * thickness)

    def apply(self, system, t, v, out) -> None:
        if self.length is None:
            self.length = 2.0 * system.state.r[self.index]
        vi = v[self.index]
        vn = np.sum(vi * self.normal, axis=1)
        vs = vi - vn[:, None] * self.normal
        f = -(self._zn * vn * self.length)[:, None] * self.normal
        f -= (self._zs * self.length)[:, None] * vs
        np.add.at(out, self.index, f)

    def get_state(self) -> dict:
        return {"length": None if self.length is None else self.length.copy()}

    def set_state(self, state: dict) -> None:
        ln = state["length"]
        self.length = None if ln is None else np.array(ln, float)


class ConstantForces:
    """Constant forces ``force`` (k, 2) on the discs ``index`` (repeats allowed): the
    reaction of walls that were removed, so that a boundary keeps its in-situ stress."""

    book = "boundary"

    def __init__(self, index, force):
        self.index = np.asarray(index, np.int64).ravel()
        self.force = np.asarray(force, float).reshape(self.index.size, 2)
        if not np.all(np.isfinite(self.force)):
            raise InputError("force", "non-finite", "the boundary forces must be finite")

    def apply(self, system, t, v, out) -> None:
        np.add.at(out, self.index, self.force)

    def get_state(self) -> dict:
        return {}

    def set_state(self, state: dict) -> None:
        """Nothing to restore."""


__all__ = ["ConstantForces", "ViscousBoundary", "outer_discs", "wave_speeds"]
