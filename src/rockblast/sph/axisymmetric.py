"""Axisymmetric SPH: the 2D passes in the meridian plane (r, z) = (x, y) plus the hoop
terms of cylindrical coordinates (docs/sph.md, "Axisymmetric").

Each particle stands for a ring: its mass is per radian, m = ρ r A (A the area it covers
in the plane), so that Σ m is the body's mass / 2π and ρ is the true density. The 2D
passes run on the planar density η = ρr with the areas A = m/η as volumes (Petschek &
Libersky 1993, J. Comput. Phys. 109:76; Brookshaw 2003, ANZIAM J. 44:C114), the force
pass on the flux r·σ:

    D (in plane) = −Σ_b A_b (v_a − v_b) ⊗ ∇W_ab,   D_θθ = g_a v_r / r
    a_a = (1/η_a) Σ_b A_b (r_a σ_a + r_b σ_b)·∇W_ab − g_a (σ_θθ / (ρ r)) e_r

the SPH form of ρ a = (1/r) ∇·(r σ) − (σ_θθ/r) e_r (g_a = 1 off the axis, below), the
cylindrical momentum equation (e.g. Timoshenko & Goodier, Theory of Elasticity, §114).
The pair weights A_a A_b are symmetric, so the forces' power is minus the strain power Σ
m σ:D/ρ exactly (energy is conserved as in 2D, and momentum along the axis exactly); the
artificial viscosity takes η̄ for ρ̄ and keeps its pairwise symmetry too. The axis r = 0
is an ordinary symmetry plane: images carry −v_r and the mirrored flux, with |r| (η > 0
on both sides), so the mirrored pairs are those of a doubled body and keep energy and
axial momentum exact. (Taking r·σ as odd across the axis instead — the signed r — gave
the same breathing periods but a net axial force from the image pairs, 1.4 % of the
axial momentum in 20 steps, and 2–5× the energy excursion: measured, not kept.) ASSUMED:
the artificial viscosity and stress act in the plane only (their hoop parts left out, as
in Brookshaw 2003).

Four things the pressurised spherical cavity (rockblast.verification.sphere, docs/sph.md)
showed, each with its test in tests/test_sph_axisymmetric.py:

* The axis kink. An image across the axis carries its particle's flux r_b σ_b at the
  position −r_b, so for a uniform σ the force pass builds σ·g with g = 1 + Σ_b' A_b
  (r_b − r_b') ∂W/∂r over such images (:func:`radial_gradient`): 0.44 on the lattice
  row next to the axis, against the hoop force's full σ_θθ/r, which left a uniform
  pressure 55 % of p/(ρr) out of equilibrium there (the gas of a cavity reached
  hundreds of m/s in a step). The hoop force and rate are therefore −g σ_θθ/(ρr) and
  g v_r/r: still each other's adjoint (energy exact), a uniform stress in equilibrium
  up to the kernel's lattice normalisation (1 %), g = 1 beyond 2h of the axis (and of a
  mirror at r = R, which has the opposite kink). ASSUMED: D_θθ = g v_r/r on the two
  rows by the axis (0.44 v_r/r on the first) is an acceptable price for that balance
  (the breathing periods moved by ≤ 0.7 %).
* One-sided interfaces (gas on rock): the pair stress is (r_a + r_b) σ of the lighter
  particle (``ring`` in interactions.stress_forces), not 2r_light σ_light.
* Adaptive h follows the area in the plane m/(ρr) (:func:`adaptive_h`), not the ring
  volume m/ρ (which shrank the gas's h to the floor in three steps).
* Lysmer–Kuhlemeyer dashpots: ``barea`` is the in-plane length, as in 2D; the ring's
  area per radian is r·barea (:func:`ring_area`), matching the per-radian mass.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from rockblast.errors import InputError
from rockblast.materials.table import ADAPT_H
from rockblast.sph.interactions import _decode, _mirror, _pair_kernel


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
        self.ring = np.zeros(n)
        self.grad_r = np.ones(n)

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

    def ring_area(self, s) -> np.ndarray:
        """Per-radian dashpot areas r·barea (:func:`ring_area`)."""
        if self.ring.size != s.n:
            self._alloc(s.n)
        ring_area(s.x, s.barea, self.ring)
        return self.ring

    def radial_gradient(self, s, hd: float, lists) -> np.ndarray:
        """g = the SPH ∂r/∂r of each particle at the geometry x − hd·v
        (:func:`radial_gradient`); ``lists`` (offsets, idx, sym_c, kernel id, σ_d)."""
        if self.grad_r.size != s.n:
            self._alloc(s.n)
        offsets, idx, sym_c, kid, sigma = lists
        radial_gradient(s.x, s.v, hd, self.area, s.h, offsets, idx, sym_c, kid, sigma, self.grad_r)
        return self.grad_r

    def hoop_rate(self, s, hd: float, lists) -> None:
        """D_θθ = g v_r/r at the mid-step geometry r − hd·v_r (where the 2D pass took D)."""
        g = self.radial_gradient(s, hd, lists)
        hoop_rate(s.x, s.v, hd, g, s.strain_rate)

    def adaptive_h(self, s, props, h_lo: float, h_hi: float) -> None:
        """h from the particle's area in the plane (:func:`adaptive_h`), after the
        constitutive pass (whose h follows the ring volume m/ρ)."""
        adaptive_h(s.x, s.mass, s.rho, s.h0, s.dx0, s.mat, props, h_lo, h_hi, s.h)

    def hoop_forces(self, s, lists) -> None:
        """−g σ_θθ/(ρr) added to the radial acceleration (g at the force geometry)."""
        g = self.radial_gradient(s, 0.0, lists)
        hoop_forces(s.x, s.rho, s.sig, g, s.acc)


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
def radial_gradient(x, v, hd, area, h, offsets, idx, sym_c, kernel_id, sigma_d, out):
    """g_a = 1 + Σ_b' A_b (r_b − r_b') ∂W_ab'/∂r_a over the images b' through a plane
    of constant r (the axis, or a mirror at r = R), at the positions x − hd·v: an image
    carries its particle's flux r_b σ_b, not r_b' σ_b, so the force pass's
    Σ A_b (r_a σ_a + r_b σ_b)·∇W sees a kink in r there and, for a uniform σ, builds
    g_a σ instead of σ (the SPH ∂r/∂r, up to the lattice's kernel normalisation).
    Scaling the hoop force and rate by it keeps a uniform stress in equilibrium by the
    axis (module docstring); g = 1 wherever no such image is in reach, 0.44 on the
    lattice row next to the axis (h = 1.3Δx)."""
    n = x.shape[0]
    for a in prange(n):
        ra = x[a, 0] - hd * v[a, 0]
        za = x[a, 1] - hd * v[a, 1]
        g = 1.0
        for k in range(offsets[a], offsets[a + 1]):
            b, m = _decode(idx[k], n)
            if m & 3 == 0:
                continue
            r0 = x[b, 0] - hd * v[b, 0]
            zb = x[b, 1] - hd * v[b, 1]
            rb, zb, _z, _u, _v, _w = _mirror(2, m, sym_c, r0, zb, 0.0, 0.0, 0.0, 0.0)
            inside, dr, _dz, _d3, _r2, _w0, _nm, fac = _pair_kernel(
                kernel_id, 2, sigma_d, ra, za, 0.0, rb, zb, 0.0, h[a], h[b]
            )
            if inside:
                g += area[b] * (r0 - rb) * fac * dr
        out[a] = g


@njit(parallel=True, cache=True, error_model="numpy")
def hoop_rate(x, v, hd, g, strain_rate):
    for a in prange(x.shape[0]):
        strain_rate[a, 2] = g[a] * v[a, 0] / (x[a, 0] - hd * v[a, 0])


@njit(parallel=True, cache=True, error_model="numpy")
def hoop_forces(x, rho, sig, g, acc):
    for a in prange(x.shape[0]):
        acc[a, 0] -= g[a] * sig[a, 2] / (rho[a] * x[a, 0])


@njit(parallel=True, cache=True, error_model="numpy")
def ring_area(x, barea, out):
    """A Lysmer–Kuhlemeyer dashpot's area per radian, r·barea: ``barea`` is the
    particle's tributary length in the meridian plane (as in 2D), the ring it stands
    for covers r·barea per radian, so that the force ρ c v (r·barea) goes with the
    per-radian mass ρ r A (the acceleration −c v barea/A, that of the 2D edge)."""
    for a in prange(x.shape[0]):
        out[a] = x[a, 0] * barea[a]


@njit(parallel=True, cache=True, error_model="numpy")
def adaptive_h(x, mass, rho, h0, dx0, mat, props, h_lo, h_hi, h):
    """Adaptive h of a ring: h = h0 √(m/(ρr))/dx0 (the area A = m/(ρr) it covers in the
    meridian plane, as the 2D h follows m/ρ), clipped to [h_lo, h_hi]·h0, for the
    materials with ADAPT_H. (The ring volume m/ρ = rA would make h grow as √r.)"""
    for a in prange(x.shape[0]):
        if props[mat[a], ADAPT_H] > 0.0:
            ha = h0[a] * math.sqrt(mass[a] / (rho[a] * x[a, 0])) / dx0[a]
            h[a] = min(max(ha, h_lo * h0[a]), h_hi * h0[a])


def adaptive_h_numpy(x, mass, rho, h0, dx0, adapt, h_lo, h_hi, h):
    """NumPy twin of :func:`adaptive_h`; ``adapt`` (N,) bool."""
    ha = np.clip(h0 * np.sqrt(mass / (rho * x[:, 0])) / dx0, h_lo * h0, h_hi * h0)
    return np.where(adapt, ha, h)


def ring_area_numpy(x, barea):
    """NumPy twin of :func:`ring_area`."""
    return x[:, 0] * barea


def radial_gradient_numpy(x, area, h, kernel_id, mirrors=((0, 0.0),)):
    """NumPy twin of :func:`radial_gradient` (hd = 0), all pairs with explicit images
    through the given (axis, coordinate) mirror planes (and their combinations)."""
    from itertools import combinations

    from rockblast.sph.kernels import kernel_numpy

    x = np.asarray(x, float)
    g = np.ones(len(x))
    hb = 0.5 * (h[:, None] + h[None, :])
    for k in range(1, len(mirrors) + 1):
        for combo in combinations(mirrors, k):
            if not any(axis == 0 for axis, _c in combo):
                continue
            xb = x.copy()
            for axis, c in combo:
                xb[:, axis] = 2.0 * c - xb[:, axis]
            d = x[:, None, :] - xb[None, :, :]
            r = np.sqrt((d**2).sum(-1))
            _w, dw = kernel_numpy(kernel_id, 2, r, hb)
            on = (r > 0) & (r < 2 * hb)
            fac = np.where(on, dw / np.where(r > 0, r, 1.0), 0.0)
            g += (area[None, :] * (x[None, :, 0] - xb[None, :, 0]) * fac * d[..., 0]).sum(1)
    return g


def hoop_rate_numpy(x, v, hd, g):
    """NumPy twin of :func:`hoop_rate`: the D_θθ column."""
    return g * v[:, 0] / (x[:, 0] - hd * v[:, 0])


def hoop_forces_numpy(x, rho, sig, g):
    """NumPy twin of :func:`hoop_forces`: the radial acceleration added."""
    return -g * sig[:, 2] / (rho * x[:, 0])
