"""Lumped (row-sum) nodal mass: m_a = Σ_e ρ0,e ∫_e N_a dV (Belytschko, Liu & Moran 2000,
§4.4.8: the row sums of the consistent mass matrix, as Σ_b N_b = 1). The integrand
N_a det J is a polynomial of degree ≤ 3 in each natural coordinate, so 2-point Gauss
quadrature per direction is exact. For a parallelogram or parallelepiped each node takes
m_e/nen; a distorted element gives its larger corners more. Axisymmetric meshes (x = r)
weight by r: m_a = Σ_e ρ0,e ∫_e N_a r dA per radian (still exact with 2 points).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from rockblast.fem.mesh import HEX_NAT, QUAD_NAT

CHUNK = 8192  # elements a pass: bounds the set-up's temporaries (x[conn] is 192 B a hex)


def lumped_mass(x: np.ndarray, conn: np.ndarray, rho0: np.ndarray, axi: bool = False) -> np.ndarray:
    """(nnode,) row-sum masses of the elements conn at the reference positions x."""
    mass = np.zeros(x.shape[0])
    for lo in range(0, conn.shape[0], CHUNK):
        c = conn[lo : lo + CHUNK]
        w = _weights(x[c], axi)
        np.add.at(mass, c.ravel(), (rho0[lo : lo + CHUNK, None] * w).ravel())
    return mass


def _weights(xe: np.ndarray, axi: bool) -> np.ndarray:
    """∫_e N_a dV (or ∫ N_a r dA) of each element (nelem, nen) with nodes xe."""
    d = xe.shape[2]
    nat = QUAD_NAT if d == 2 else HEX_NAT
    w = np.zeros(xe.shape[:2])
    g = 1.0 / math.sqrt(3.0)
    for q in itertools.product((-g, g), repeat=d):
        q = np.array(q)
        base = 1.0 + nat * q[None, :]
        N = np.prod(base, axis=1) * 0.5**d
        dN = (
            np.stack(
                [nat[:, j] * np.prod(np.delete(base, j, axis=1), axis=1) for j in range(d)], axis=1
            )
            * 0.5**d
        )
        det = np.linalg.det(np.einsum("eai,aj->eij", xe, dN))
        if axi:
            det = det * (xe[:, :, 0] @ N)
        w += det[:, None] * N[None, :]
    return w
