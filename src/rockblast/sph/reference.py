"""Slow, obviously-correct all-pairs NumPy version of the SPH rates (for tests only).

Same equations as :mod:`rockblast.sph.interactions` (see its docstring), written with
(N, N) pair matrices and full 3×3 tensors, without neighbour lists or symmetry planes.
"""

from __future__ import annotations

import numpy as np

from rockblast.materials.tensors import positive_part_scaled_numpy, voigt_to_matrix
from rockblast.sph.kernels import kernel_numpy, shape_numpy
from rockblast.sph.state import FIXED


def rates_numpy(
    dim,
    x,
    v,
    mass,
    rho,
    c,
    h,
    mat,
    sigma,
    rstress,
    kernel_id,
    av,
    as_n,
    as_winv,
    xsph_eps,
    hd=0.0,
    acc=None,
    one_sided=10.0,
    ring=False,
):
    """(acc, L, de_av, de_as, xsph): acc the total acceleration, L the (N, 3, 3) velocity
    gradient ∂v_i/∂x_j, de_av and de_as the viscous and artificial-stress heating.

    As in the compiled passes: L, viscosity and XSPH at the mid-step positions x − hd·v;
    the viscous heating and the artificial-stress work with the predicted velocity
    v + hd·acc (``acc`` the previous acceleration, zero if None); the stress force at x.
    A pair of different materials whose densities differ by more than ``one_sided`` is
    one-sided: pair stress (and artificial stress) 2σ of the lighter particle, and only
    the lighter particle counts it in L, with weight 2V_b. ``ring`` (axisymmetric: σ
    holds the fluxes r·σ, r = x[:, 0] > 0): the one-sided pair stress is (r_a + r_b)σ of
    the lighter particle, i.e. its flux times 1 + r_heavy/r_light; L as without.
    """
    n = x.shape[0]
    hb = 0.5 * (h[:, None] + h[None, :])

    def pad(a):  # (N, dim) → (N, 3), zero beyond dim
        out = np.zeros((n, 3))
        out[:, :dim] = a
        return out

    def pair_geometry(pos):
        dx = pos[:, None, :] - pos[None, :, :]
        r = np.sqrt((dx**2).sum(-1))
        w, dwdr = kernel_numpy(kernel_id, dim, r, hb)
        on = (r > 0) & (r < 2 * hb)
        grad = np.where(on[..., None], (dwdr / np.where(r > 0, r, 1.0))[..., None] * dx, 0.0)
        return dx, r, w, on, grad

    v3 = pad(v)
    vp = v3 + hd * (pad(acc) if acc is not None else 0.0)  # predicted end-of-step velocity
    vol = mass / rho
    dv = v3[:, None, :] - v3[None, :, :]
    dvp = vp[:, None, :] - vp[None, :, :]
    # one-sided interface pairs: k_a weights σ_a (and the pair in L_a), k_b weights σ_b
    ra, rb = rho[:, None], rho[None, :]
    one = (mat[:, None] != mat[None, :]) & ((ra > one_sided * rb) | (rb > one_sided * ra))
    k_a = np.where(one, np.where(ra < rb, 2.0, 0.0), 1.0)
    k_b = np.where(one, np.where(rb < ra, 2.0, 0.0), 1.0)
    k_la = k_a  # the velocity-gradient weights
    if ring:
        r_a, r_b = np.abs(x[:, 0])[:, None], np.abs(x[:, 0])[None, :]
        k_a = np.where(one, np.where(ra < rb, 1.0 + r_b / r_a, 0.0), 1.0)
        k_b = np.where(one, np.where(rb < ra, 1.0 + r_a / r_b, 0.0), 1.0)

    # kinematics pass, mid-step geometry
    dx, r, w, on, grad = pair_geometry(pad(x) - hd * v3)
    lvel = -np.einsum("ab,b,abi,abj->aij", k_la, vol, dv, grad)
    vr = (dv * dx).sum(-1)
    mu = hb * vr / (r**2 + 0.01 * hb**2)
    alpha = 0.5 * (av[mat, 0][:, None] + av[mat, 0][None, :])
    beta = 0.5 * (av[mat, 1][:, None] + av[mat, 1][None, :])
    pi = np.where(
        on & (vr < 0),
        (-alpha * 0.5 * (c[:, None] + c[None, :]) * mu + beta * mu**2)
        / (0.5 * (rho[:, None] + rho[None, :])),
        0.0,
    )
    acc_av = -np.einsum("b,ab,abi->ai", mass, pi, grad)
    de_av = 0.5 * np.einsum("b,ab,abi,abi->a", mass, pi, dvp, grad)
    same = mat[:, None] == mat[None, :]
    wx = np.where(
        on & same, xsph_eps * mass[None, :] / (0.5 * (rho[:, None] + rho[None, :])) * w, 0.0
    )
    xs = -np.einsum("ab,abi->ai", wx, dv)

    # stress pass, end-of-step geometry
    dx, r, w, on, grad = pair_geometry(pad(x))
    sig = voigt_to_matrix(sigma)
    ras = voigt_to_matrix(rstress)
    fw = np.where(on, shape_numpy(kernel_id, dim, r / hb)[0] * as_winv, 0.0) ** as_n
    ka, kb = k_a[..., None, None], k_b[..., None, None]
    as_pair = fw[..., None, None] * (ka * ras[:, None] + kb * ras[None, :])
    pair = ka * sig[:, None] + kb * sig[None, :] + as_pair
    acc_t = np.einsum("b,abij,abj->ai", vol, pair, grad) / rho[:, None] + acc_av
    de_as = -0.5 * np.einsum("b,abi,abij,abj->a", vol, dvp, as_pair, grad) / rho
    return acc_t[:, :dim], lvel, de_av, de_as, xs[:, :dim]


def artificial_stress_numpy(sigma, eps):
    """R per particle from the principal stresses (Gray et al. 2001)."""
    return np.array(
        [
            positive_part_scaled_numpy(s, e) if e > 0 else np.zeros(6)
            for s, e in zip(sigma, eps, strict=True)
        ]
    )


def is_fixed(flags):
    return (flags & FIXED) != 0
