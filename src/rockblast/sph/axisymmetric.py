"""Axisymmetric SPH: the 2D passes in the meridian plane (r, z) = (x, y) plus the hoop
terms of cylindrical coordinates (docs/sph.md, "Axisymmetric").

Each particle stands for a ring: its mass is per radian, m = ρ r A (A the area it covers
in the plane), so that Σ m is the body's mass / 2π and ρ is the true density. The 2D
passes run on the planar density η = ρr with the areas A = m/η as volumes (Petschek &
Libersky 1993, J. Comput. Phys. 109:76; Brookshaw 2003, ANZIAM J. 44:C114), the force
pass on the flux r·σ:

    D (in plane) = −Σ_b A_b (v_a − v_b) ⊗ ∇W_ab,   D_θθ = v_r / r
    a_a = (1/η_a) Σ_b A_b (r_a σ_a + r_b σ_b)·∇W_ab − (σ_θθ / (ρ r)) e_r

the SPH form of ρ a = (1/r) ∇·(r σ) − (σ_θθ/r) e_r, the cylindrical momentum equation
(e.g. Timoshenko & Goodier, Theory of Elasticity, §114). The pair weights A_a A_b are
symmetric, so the forces' power is minus the strain power Σ m σ:D/ρ exactly (energy is
conserved as in 2D, and momentum along the axis exactly); the artificial viscosity takes
η̄ for ρ̄ and keeps its pairwise symmetry too. The axis r = 0 is an ordinary symmetry
plane: images carry −v_r and the mirrored flux, with |r| (η > 0 on both sides), so the
mirrored pairs are those of a doubled body and keep energy and axial momentum exact.
(Taking r·σ as odd across the axis instead — the signed r — gave the same breathing
periods but a net axial force from the image pairs, 1.4 % of the axial momentum in 20
steps, and 2–5× the energy excursion: measured, not kept.) ASSUMED: the artificial
viscosity and stress act in the plane only (their hoop parts left out, as in Brookshaw
2003).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from rockblast.errors import InputError


def check(config, state):
    """The :class:`Axisymmetric` terms of a state, after checking what they need."""
    if state.dim != 2:
        raise InputError("axisymmetric", state.dim, "needs a 2D (r, z) state")
    if state.n and not np.all(state.x[:, 0] > 0.0):
        raise InputError("axisymmetric", float(state.x[:, 0].min()), "needs every r > 0")
    if not any(int(a) == 0 and float(c) == 0.0 for a, c in config.symmetry):
        raise InputError("symmetry", config.symmetry, "axisymmetric needs the axis (0, 0.0)")
    return Axisymmetric(state.n)


class Axisymmetric:
    """Scratch for the planar fields and fluxes, and the hoop terms (module docstring)."""

    def __init__(self, n: int):
        self._alloc(n)

    def _alloc(self, n):
        self.eta, self.area = np.zeros(n), np.zeros(n)
        self.flux, self.rflux = np.zeros((n, 6)), np.zeros((n, 6))

    def planar(self, s):
        """(η = ρr, A = V/r) of the particles now: what the 2D sums take."""
        if self.eta.size != s.n:
            self._alloc(s.n)
        planar_fields(s.x, s.rho, s.vol, self.eta, self.area)
        return self.eta, self.area

    def fluxes(self, s, artificial: bool):
        """r·σ and r·R (the artificial stress) for the force pass."""
        scale_rows(s.x, s.sig, self.flux)
        if artificial:
            scale_rows(s.x, s.rstress, self.rflux)
        return self.flux, self.rflux

    def hoop_rate(self, s, hd: float) -> None:
        """D_θθ = v_r/r at the mid-step geometry r − hd·v_r (where the 2D pass took D)."""
        hoop_rate(s.x, s.v, hd, s.strain_rate)

    def hoop_forces(self, s) -> None:
        """−σ_θθ/(ρr) added to the radial acceleration."""
        hoop_forces(s.x, s.rho, s.sig, s.acc)


@njit(parallel=True, cache=True, error_model="numpy")
def planar_fields(x, rho, vol, eta, area):
    for a in prange(x.shape[0]):
        r = x[a, 0]
        eta[a] = rho[a] * r
        area[a] = vol[a] / r


@njit(parallel=True, cache=True, error_model="numpy")
def scale_rows(x, t, out):
    for a in prange(x.shape[0]):
        for k in range(6):
            out[a, k] = x[a, 0] * t[a, k]


@njit(parallel=True, cache=True, error_model="numpy")
def hoop_rate(x, v, hd, strain_rate):
    for a in prange(x.shape[0]):
        strain_rate[a, 2] = v[a, 0] / (x[a, 0] - hd * v[a, 0])


@njit(parallel=True, cache=True, error_model="numpy")
def hoop_forces(x, rho, sig, acc):
    for a in prange(x.shape[0]):
        acc[a, 0] -= sig[a, 2] / (rho[a] * x[a, 0])


def hoop_rate_numpy(x, v, hd):
    """NumPy twin of :func:`hoop_rate`: the D_θθ column."""
    return v[:, 0] / (x[:, 0] - hd * v[:, 0])


def hoop_forces_numpy(x, rho, sig):
    """NumPy twin of :func:`hoop_forces`: the radial acceleration added."""
    return -sig[:, 2] / (rho * x[:, 0])
