"""Boundary conditions: viscous (non-reflecting) edges, ground contact, initial stress.

Rigid walls are layers of ``FIXED`` particles (they enter every sum and do not move) and
symmetry planes are mirror images in the neighbour search (neighbours.py); free surfaces
need nothing in SPH.

* Lysmer & Kuhlemeyer (1969, J. Eng. Mech. Div. ASCE 95:859) dashpots: traction
  t = −ρ c_p v_n n − ρ c_s v_t on the outermost layer, applied as the force t·A with A the
  particle's tributary length (2D, per unit thickness) or area (3D) in ``barea`` and the
  outward normal in ``bnormal``; c_p² = c² + 4G/(3ρ), c_s² = G/ρ.
* Ground: particles that cross the plane x_axis = level are put back on it, lose their
  inward normal velocity and slide with Coulomb friction (tangential speed reduced by
  μ times the normal speed removed) or stop (μ = inf); optionally only over a span of
  another coordinate (a floor in front of the toe, not under the bench).
* In-situ stress: a given Cauchy stress σ (Voigt, tension positive) is split into
  p = −tr σ/3 and S = σ + pI; the density is set so that the EOS gives that p.
  Geostatic: σ_v = −ρ g depth, σ_h = K0 σ_v (Jaky 1944: K0 ≈ 1 − sin φ).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from rockblast.errors import InputError
from rockblast.materials.eos.compiled import eos_pressure_sound_numpy
from rockblast.materials.table import SHEAR
from rockblast.sph.state import FIXED, VISCOUS


@dataclass(frozen=True)
class Ground:
    """A ground plane x[axis] = level; ``friction`` μ (None or inf: particles stop).

    ``span`` (lo, hi) limits the plane to lo ≤ x[span_axis] ≤ hi, e.g. a bench floor that
    starts at the toe and goes on beyond the model (default: everywhere). A particle
    below the plane that moves into the span is put on it at once, so the span should
    start where no material lies below the plane."""

    axis: int
    level: float
    friction: float | None = None
    span: tuple = (-math.inf, math.inf)
    span_axis: int = 0

    def __post_init__(self):
        everywhere = tuple(self.span) == (-math.inf, math.inf)
        if self.span_axis == self.axis and not everywhere:
            raise InputError(
                "ground.span_axis",
                self.span_axis,
                f"must differ from the plane's normal axis {self.axis}",
            )
        lo, hi = (float(v) for v in self.span)
        if not lo <= hi:
            raise InputError("ground.span", self.span, "needs lo <= hi")

    def arrays(self) -> tuple[float, float, float, int]:
        """(μ, lo, hi, span_axis) for the compiled functions; μ < 0 means stop."""
        mu = self.friction
        mu = -1.0 if mu is None or math.isinf(mu) else float(mu)
        return mu, float(self.span[0]), float(self.span[1]), int(self.span_axis)


@njit(parallel=True, cache=True, error_model="numpy")
def viscous_forces(vp, rho, c, mass, mat, damage, flags, bnormal, barea, props, acc):
    """Add the Lysmer–Kuhlemeyer dashpot acceleration of every ``VISCOUS`` particle."""
    n, d = vp.shape
    for a in prange(n):
        if not flags[a] & VISCOUS or flags[a] & FIXED:
            continue
        g = props[mat[a], SHEAR] * (1.0 - damage[a])
        cpw = math.sqrt(c[a] * c[a] + 4.0 / 3.0 * g / rho[a])
        cs = math.sqrt(g / rho[a])
        vn = 0.0
        for k in range(d):
            vn += vp[a, k] * bnormal[a, k]
        f = rho[a] * barea[a] / mass[a]
        for k in range(d):
            vnk = vn * bnormal[a, k]
            acc[a, k] -= f * (cpw * vnk + cs * (vp[a, k] - vnk))


def viscous_forces_numpy(vp, rho, c, mass, mat, damage, flags, bnormal, barea, props):
    """Reference twin: the dashpot accelerations (N, dim)."""
    g = props[mat, SHEAR] * (1.0 - damage)
    cpw = np.sqrt(c**2 + 4.0 / 3.0 * g / rho)
    cs = np.sqrt(g / rho)
    vn = (vp * bnormal).sum(axis=1, keepdims=True) * bnormal
    on = ((flags & VISCOUS) != 0) & ((flags & FIXED) == 0)
    out = -(rho * barea / mass)[:, None] * (cpw[:, None] * vn + cs[:, None] * (vp - vn))
    return np.where(on[:, None], out, 0.0)


@njit(parallel=True, cache=True, error_model="numpy")
def ground_positions(x, axis, level, lo, hi, span_axis):
    """Put particles that crossed the ground (within its span) back on it."""
    for a in prange(x.shape[0]):
        if x[a, axis] < level and lo <= x[a, span_axis] <= hi:
            x[a, axis] = level


def ground_positions_numpy(x, axis, level, lo, hi, span_axis):
    """Reference twin: positions (N, dim) after the ground projection."""
    out = np.array(x, dtype=float)
    on = (out[:, axis] < level) & (out[:, span_axis] >= lo) & (out[:, span_axis] <= hi)
    out[on, axis] = level
    return out


@njit(parallel=True, cache=True, error_model="numpy")
def ground_velocities(x, v, axis, level, mu, lo, hi, span_axis):
    """On the ground: remove the inward normal speed Δv_n and reduce the tangential speed
    v_t by μΔv_n (Coulomb friction as an impulse: the normal impulse mΔv_n bounds the
    tangential one; under gravity Δv_n = g dt per step, so a sliding particle decelerates
    at μg), never reversing it; μ < 0 stops the particle."""
    n, d = x.shape
    for a in prange(n):
        if x[a, axis] > level or v[a, axis] >= 0.0:
            continue
        if x[a, span_axis] < lo or x[a, span_axis] > hi:
            continue
        dvn = -v[a, axis]
        v[a, axis] = 0.0
        vt2 = 0.0
        for k in range(d):
            if k != axis:
                vt2 += v[a, k] * v[a, k]
        vt = math.sqrt(vt2)
        if vt == 0.0:
            continue
        f = 0.0 if mu < 0.0 else max(0.0, 1.0 - mu * dvn / vt)
        for k in range(d):
            if k != axis:
                v[a, k] *= f


def ground_velocities_numpy(x, v, axis, level, mu, lo, hi, span_axis):
    """Reference twin: velocities (N, dim) after the ground contact."""
    x = np.asarray(x, dtype=float)
    out = np.array(v, dtype=float)
    on = (x[:, axis] <= level) & (out[:, axis] < 0.0)
    on &= (x[:, span_axis] >= lo) & (x[:, span_axis] <= hi)
    dvn = -out[:, axis]
    tang = out.copy()
    tang[:, axis] = 0.0
    vt = np.linalg.norm(tang, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.where(vt > 0.0, np.maximum(0.0, 1.0 - mu * dvn / vt), 1.0)
    f = np.where(mu < 0.0, 0.0, f)
    new = tang * f[:, None]
    out[on] = new[on]
    return out


def apply_ground(state, ground: Ground, positions: bool) -> None:
    mu, lo, hi, span_axis = ground.arrays()
    if positions:
        ground_positions(state.x, ground.axis, ground.level, lo, hi, span_axis)
    else:
        ground_velocities(state.x, state.v, ground.axis, ground.level, mu, lo, hi, span_axis)


def density_for_pressure(eos_id, eos_par, p_target, rho_guess, e, iters: int = 80):
    """ρ with p_EOS(ρ, e) = p_target by bisection in [ρ/4, 4ρ] (vectorised)."""
    lo = np.asarray(rho_guess, dtype=float) * 0.25
    hi = np.asarray(rho_guess, dtype=float) * 4.0
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        p, _c = eos_pressure_sound_numpy(eos_id, eos_par, mid, e)
        low = p < p_target
        lo = np.where(low, mid, lo)
        hi = np.where(low, hi, mid)
    return 0.5 * (lo + hi)


def apply_stress(state, table, sigma, select=None) -> None:
    """Set S, p and ρ from a Cauchy stress ``sigma`` (N, 6) on the selected particles
    (default: every particle of a material with strength)."""
    sigma = np.broadcast_to(np.asarray(sigma, dtype=float), (state.n, 6))
    if select is None:
        select = table.has_strength()[state.mat]
    p = -(sigma[:, 0] + sigma[:, 1] + sigma[:, 2]) / 3.0
    for m in range(table.nmat):
        idx = np.nonzero(select & (state.mat == m))[0]
        if idx.size == 0:
            continue
        state.rho[idx] = density_for_pressure(
            table.eos_id[m], table.eos_par[m], p[idx], state.rho[idx], state.e[idx]
        )
        state.S[idx] = sigma[idx]
        state.S[idx, :3] += p[idx, None]
        state.p[idx] = p[idx]


def geostatic_stress(
    state, surface: float, g: float, k0: float, axis: int | None = None, rho=None
) -> np.ndarray:
    """Voigt σ (N, 6): σ_v = −ρ g (surface − x_axis) (ρ of each particle, or ``rho``),
    σ_h = K0 σ_v on the other axes (and σ_zz in plane strain); shear zero."""
    axis = state.dim - 1 if axis is None else axis
    dens = state.rho if rho is None else np.broadcast_to(rho, (state.n,))
    depth = np.maximum(surface - state.x[:, axis], 0.0)
    sv = -dens * g * depth
    sig = np.zeros((state.n, 6))
    sig[:, :3] = (k0 * sv)[:, None]
    sig[:, axis] = sv
    return sig
