"""Tensor helpers shared by every material model, on six-component Voigt rows.

A symmetric tensor is stored as (xx, yy, zz, xy, yz, zx) with *tensor* shear components
(not engineering shears); ``VOIGT_PAIRS`` gives the (row, column) of each slot. The spin
Ω = ½(L − Lᵀ) is stored as (Ω_xy, Ω_yz, Ω_zx). Written on scalars: a 3×3 scratch array
per point and step would be a heap allocation inside the solvers' parallel loops. The
NumPy twins below use full 3×3 matrices, so that they are an independent reference.

- J2 = ½ S:S of a deviator, √J2 and the von Mises stress q = √(3 J2);
- the Jaumann rate S += (ΩS − SΩ)dt (objective stress rate; Libersky & Petschek 1991,
  Gray, Monaghan & Swift 2001) and the elastic trial S += 2G dev(D)dt (Hooke's law in
  rate form; Wilkins 1964);
- the radial return of a J2 deviator to √J2 = k (Simo & Hughes 1998, box 3.2);
- principal values (closed form in plane, cyclic Jacobi in 3D) and the Gray–Monaghan
  artificial stress from the positive principal part.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

VOIGT_PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (2, 0))


@njit(cache=True, inline="always", error_model="numpy")
def j2(S):
    """J2 = ½ S:S of a deviatoric Voigt row."""
    return 0.5 * (S[0] * S[0] + S[1] * S[1] + S[2] * S[2]) + S[3] * S[3] + S[4] * S[4] + S[5] * S[5]


@njit(cache=True, inline="always", error_model="numpy")
def sqrt_j2(S):
    """√J2 of a deviatoric Voigt row."""
    return math.sqrt(j2(S))


@njit(cache=True, error_model="numpy")
def equivalent_stress(S):
    """q = √(3 J2) of a deviatoric Voigt row (the von Mises stress)."""
    return math.sqrt(3.0 * j2(S))


@njit(cache=True, inline="always", error_model="numpy")
def equivalent_rate(rate):
    """ε̇_eq = √(⅔ D:D) of a Voigt tensor row (tensor shear components)."""
    return math.sqrt(
        2.0
        / 3.0
        * (
            rate[0] ** 2
            + rate[1] ** 2
            + rate[2] ** 2
            + 2.0 * (rate[3] ** 2 + rate[4] ** 2 + rate[5] ** 2)
        )
    )


@njit(cache=True, inline="always", error_model="numpy")
def jaumann_rotate(S, w, dt):
    """S += (ΩS − SΩ)dt for antisymmetric Ω with Ω_xy = w0, Ω_yz = w1, Ω_zx = w2."""
    sxx, syy, szz, sxy, syz, szx = S[0], S[1], S[2], S[3], S[4], S[5]
    # Ω = [[0, w0, -w2], [-w0, 0, w1], [w2, -w1, 0]];  (ΩS − SΩ) = ΩS + (ΩS)ᵀ
    w0, w1, w2 = w[0] * dt, w[1] * dt, w[2] * dt
    # rows of ΩS
    a00 = w0 * sxy - w2 * szx
    a01 = w0 * syy - w2 * syz
    a02 = w0 * syz - w2 * szz
    a10 = -w0 * sxx + w1 * szx
    a11 = -w0 * sxy + w1 * syz
    a12 = -w0 * szx + w1 * szz
    a20 = w2 * sxx - w1 * sxy
    a21 = w2 * sxy - w1 * syy
    a22 = w2 * szx - w1 * syz
    S[0] = sxx + 2.0 * a00
    S[1] = syy + 2.0 * a11
    S[2] = szz + 2.0 * a22
    S[3] = sxy + a01 + a10
    S[4] = syz + a12 + a21
    S[5] = szx + a20 + a02


@njit(cache=True, inline="always", error_model="numpy")
def elastic_trial(S, rate, G, dt):
    """S += 2G dev(D)·dt."""
    tr = (rate[0] + rate[1] + rate[2]) / 3.0
    g2 = 2.0 * G * dt
    S[0] += g2 * (rate[0] - tr)
    S[1] += g2 * (rate[1] - tr)
    S[2] += g2 * (rate[2] - tr)
    S[3] += g2 * rate[3]
    S[4] += g2 * rate[4]
    S[5] += g2 * rate[5]


@njit(cache=True, error_model="numpy")
def rotate_and_trial(S, rate, spin, dt, G):
    """S += (ΩS − SΩ)dt + 2G dev(D)dt: :func:`jaumann_rotate` then :func:`elastic_trial`,
    the predictor every strength model uses (RHT and JH-2 through this name; they had a
    fused form of their own, which rounded differently in the last bit)."""
    jaumann_rotate(S, spin, dt)
    elastic_trial(S, rate, G, dt)


@njit(cache=True, inline="always", error_model="numpy")
def radial_return(S, G, sj2_yield, rho):
    """Scale S back to √J2 = ``sj2_yield`` if outside; (w_dis J/kg, Δε_p equivalent).

    At fixed pressure the return of a J2 flow is radial in the deviatoric plane and exact
    for any step; Δε_p = Δq/(3G) with q = √3 √J2 (Simo & Hughes 1998, box 3.2). A yield
    level ≤ 0 (no strength) zeroes S.
    """
    sj2 = sqrt_j2(S)
    if sj2_yield <= 0.0:
        q_tr = math.sqrt(3.0) * sj2
        for i in range(6):
            S[i] = 0.0
        return 0.0, q_tr / (3.0 * G) if G > 0.0 else 0.0
    if sj2 <= sj2_yield:
        return 0.0, 0.0
    f = sj2_yield / sj2
    for i in range(6):
        S[i] *= f
    deps_p = math.sqrt(3.0) * (sj2 - sj2_yield) / (3.0 * G)
    return math.sqrt(3.0) * sj2_yield * deps_p / rho, deps_p


@njit(cache=True, error_model="numpy")
def _jacobi3(a, v):
    """Eigen-decomposition of the symmetric 3×3 ``a`` in place (cyclic Jacobi)."""
    for i in range(3):
        for j in range(3):
            v[i, j] = 1.0 if i == j else 0.0
    for _sweep in range(50):
        off = a[0, 1] ** 2 + a[0, 2] ** 2 + a[1, 2] ** 2
        scale = a[0, 0] ** 2 + a[1, 1] ** 2 + a[2, 2] ** 2
        if off <= 1e-30 * scale or off == 0.0:
            return
        for p_ in range(2):
            for q in range(p_ + 1, 3):
                apq = a[p_, q]
                if apq == 0.0:
                    continue
                theta = 0.5 * (a[q, q] - a[p_, p_]) / apq
                t = math.copysign(1.0, theta) / (abs(theta) + math.sqrt(theta * theta + 1.0))
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                for k in range(3):
                    akp, akq = a[k, p_], a[k, q]
                    a[k, p_] = c * akp - s * akq
                    a[k, q] = s * akp + c * akq
                for k in range(3):
                    apk, aqk = a[p_, k], a[q, k]
                    a[p_, k] = c * apk - s * aqk
                    a[q, k] = s * apk + c * aqk
                for k in range(3):
                    vkp, vkq = v[k, p_], v[k, q]
                    v[k, p_] = c * vkp - s * vkq
                    v[k, q] = s * vkp + c * vkq


@njit(cache=True, error_model="numpy")
def _eigen3(t):
    """Jacobi eigen-decomposition of a symmetric Voigt tensor: (a, v) with the eigenvalues
    on a's diagonal and the eigenvectors in v's columns (general 3D tensors only)."""
    a = np.empty((3, 3))
    v = np.empty((3, 3))
    for i in range(6):
        a[VOIGT_PAIRS[i][0], VOIGT_PAIRS[i][1]] = t[i]
        a[VOIGT_PAIRS[i][1], VOIGT_PAIRS[i][0]] = t[i]
    _jacobi3(a, v)
    return a, v


@njit(cache=True, inline="always", error_model="numpy")
def positive_part_scaled(t, eps, out):
    """out = −eps Σ_i max(λ_i, 0) n_i n_iᵀ for a symmetric Voigt tensor t.

    Gray, Monaghan & Swift (2001) artificial stress from the principal stresses; in-plane
    tensors (yz = zx = 0, so also 1D and plane strain) use the closed-form 2×2 rotation.
    """
    if t[4] == 0.0 and t[5] == 0.0:
        # principal values m ± R and the double angle 2θ of the in-plane 2×2 block, without
        # trigonometric calls: cos 2θ = d/R, sin 2θ = t_xy/R
        m = 0.5 * (t[0] + t[1])
        d = 0.5 * (t[0] - t[1])
        rad = math.sqrt(d * d + t[3] * t[3])
        c2, s2 = (d / rad, t[3] / rad) if rad > 0.0 else (1.0, 0.0)
        l1 = m + rad
        l2 = m - rad
        r1 = -eps * l1 if l1 > 0.0 else 0.0
        r2 = -eps * l2 if l2 > 0.0 else 0.0
        out[0] = 0.5 * ((1.0 + c2) * r1 + (1.0 - c2) * r2)
        out[1] = 0.5 * ((1.0 - c2) * r1 + (1.0 + c2) * r2)
        out[2] = -eps * t[2] if t[2] > 0.0 else 0.0
        out[3] = 0.5 * s2 * (r1 - r2)
        out[4] = 0.0
        out[5] = 0.0
        return
    a, v = _eigen3(t)
    for i in range(6):
        out[i] = 0.0
    for k in range(3):
        lam = a[k, k]
        if lam > 0.0:
            for i in range(6):
                out[i] -= eps * lam * v[VOIGT_PAIRS[i][0], k] * v[VOIGT_PAIRS[i][1], k]


@njit(cache=True, inline="always", error_model="numpy")
def max_principal(t):
    """Largest eigenvalue of a symmetric Voigt tensor."""
    if t[4] == 0.0 and t[5] == 0.0:
        m = 0.5 * (t[0] + t[1])
        r = math.sqrt(0.25 * (t[0] - t[1]) ** 2 + t[3] * t[3])
        return max(m + r, t[2])
    a, v = _eigen3(t)
    return max(a[0, 0], max(a[1, 1], a[2, 2]))


# --------------------------------------------------------------------- NumPy twins


def voigt_to_matrix(v6) -> np.ndarray:
    """(..., 6) Voigt rows → (..., 3, 3) symmetric matrices."""
    v6 = np.asarray(v6, dtype=np.float64)
    m = np.zeros(v6.shape[:-1] + (3, 3))
    for i, (a, b) in enumerate(VOIGT_PAIRS):
        m[..., a, b] = v6[..., i]
        m[..., b, a] = v6[..., i]
    return m


def matrix_to_voigt(m) -> np.ndarray:
    """(..., 3, 3) symmetric matrices → (..., 6) Voigt rows."""
    m = np.asarray(m)
    return np.stack([m[..., a, b] for a, b in VOIGT_PAIRS], axis=-1)


def spin_matrix(spin) -> np.ndarray:
    """The antisymmetric 3×3 Ω of (Ω_xy, Ω_yz, Ω_zx)."""
    w0, w1, w2 = spin[0], spin[1], spin[2]
    return np.array([[0.0, w0, -w2], [-w0, 0.0, w1], [w2, -w1, 0.0]])


def trial_deviator_np(S, rate, spin, dt, G) -> np.ndarray:
    """Twin of the predictor with 3×3 matrices: s + (Ωs − sΩ)dt + 2G dev(D)dt (Voigt)."""
    om = dt * spin_matrix(spin)
    de = dt * voigt_to_matrix(rate)
    s = voigt_to_matrix(S)
    s = s + om @ s - s @ om + 2.0 * G * (de - np.trace(de) / 3.0 * np.eye(3))
    return matrix_to_voigt(s)


def sqrt_j2_np(S) -> float:
    """√(½ s:s) from the full matrix of a Voigt deviator."""
    s = voigt_to_matrix(S)
    return float(np.sqrt(0.5 * np.sum(s * s)))


def radial_return_np(s, G, lim, rho):
    """Twin of :func:`radial_return` on a trial deviator s; (S_new, w, Δε_p)."""
    sj2 = sqrt_j2_np(s)
    if lim <= 0.0:
        return np.zeros(6), 0.0, np.sqrt(3.0) * sj2 / (3.0 * G)
    if sj2 <= lim:
        return s, 0.0, 0.0
    dep = np.sqrt(3.0) * (sj2 - lim) / (3.0 * G)
    return s * lim / sj2, np.sqrt(3.0) * lim * dep / rho, dep


def positive_part_scaled_numpy(t, eps):
    """Twin of :func:`positive_part_scaled` using numpy.linalg.eigh."""
    lam, vec = np.linalg.eigh(voigt_to_matrix(t))
    r = (vec * np.where(lam > 0, -eps * lam, 0.0)) @ vec.T
    return matrix_to_voigt(r)
