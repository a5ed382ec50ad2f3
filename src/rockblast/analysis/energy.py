"""Energy partition from particle fields (any solver: plain arrays).

Stress in Voigt order (xx, yy, zz, xy, yz, zx) with all six components in every dimension
(plane strain carries σzz); S is the deviatoric stress, p the pressure (positive in
compression). In 2D plane strain masses are per unit thickness, so energies are J/m.
"""

from __future__ import annotations

import numpy as np

from rockblast.errors import InputError


def kinetic_energy(mass, v) -> float:
    """E_K = Σ ½ m |v|²."""
    v = np.asarray(v, float)
    v2 = v * v if v.ndim == 1 else np.sum(v * v, axis=1)
    return float(0.5 * np.sum(np.asarray(mass, float) * v2))


def internal_energy(mass, e) -> float:
    """E_I = Σ m e (e specific internal energy, J/kg)."""
    return float(np.sum(np.asarray(mass, float) * np.asarray(e, float)))


def deviatoric_norm2(S) -> np.ndarray:
    """S:S = S_xx² + S_yy² + S_zz² + 2 (S_xy² + S_yz² + S_zx²) for Voigt rows (n, 6)."""
    S = np.asarray(S, float)
    if S.ndim != 2 or S.shape[1] != 6:
        raise InputError("S", S.shape, "expected Voigt rows (n, 6): xx, yy, zz, xy, yz, zx")
    return np.sum(S[:, :3] ** 2, axis=1) + 2.0 * np.sum(S[:, 3:] ** 2, axis=1)


def strain_energy_density(p, S, bulk, shear) -> np.ndarray:
    """Elastic energy per unit volume of isotropic linear elasticity split into volumetric
    and deviatoric parts: w = p²/(2K) + S:S/(4G) (e.g. Timoshenko & Goodier, Theory of
    Elasticity, §§ on strain energy; S:S/(4G) = J₂/(2G)). K or G of 0 (fluids, fully damaged
    material) contributes nothing for that part."""
    k = np.asarray(bulk, float)
    g = np.asarray(shear, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        vol = np.where(k > 0, np.asarray(p, float) ** 2 / (2.0 * k), 0.0)
        dev = np.where(g > 0, deviatoric_norm2(S) / (4.0 * g), 0.0)
    return vol + dev


def strain_energy(mass, rho, p, S, bulk, shear) -> float:
    """E_S = Σ (m/ρ) (p²/(2K) + S:S/(4G)); K, G scalars or per particle (see
    :func:`per_particle`)."""
    vol = np.asarray(mass, float) / np.asarray(rho, float)
    return float(np.sum(vol * strain_energy_density(p, S, bulk, shear)))


def per_particle(mat, table) -> np.ndarray:
    """Per-particle values from a {material id: value} table (missing ids give 0)."""
    mat = np.asarray(mat, np.int64)
    out = np.zeros(mat.shape)
    for key, value in table.items():
        out[mat == key] = value
    return out


def dissipated_energy(total, kinetic, strain, internal=0.0) -> float:
    """E_D = E_input − E_K − E_S − E_I: what the fields no longer hold (plastic work,
    fracture, artificial viscosity and energy lost through non-reflecting boundaries)."""
    return float(total - kinetic - strain - internal)


def energy_partition(
    total, mass, v, rho=None, p=None, S=None, bulk=None, shear=None, e=None
) -> dict:
    """Kinetic, strain, internal and dissipated energies (J, J/m in 2D) and their fractions
    of ``total`` (the input energy, e.g. the explosive's chemical energy)."""
    ek = kinetic_energy(mass, v)
    es = 0.0 if S is None else strain_energy(mass, rho, p, S, bulk, shear)
    ei = 0.0 if e is None else internal_energy(mass, e)
    ed = dissipated_energy(total, ek, es, ei)
    out = {
        "input_J": float(total),
        "kinetic_J": ek,
        "strain_J": es,
        "internal_J": ei,
        "dissipated_J": ed,
    }
    for name in ("kinetic", "strain", "internal", "dissipated"):
        out[f"{name}_fraction"] = out[f"{name}_J"] / total if total else float("nan")
    return out


def reference_energy(table) -> float:
    """E_ref = |E_K + E_I + E_HG|(0) + |W_L| + |W_X|(end) of a recorded energy ``table``
    ({column: array} as in ``energy.csv``, docs/output.md): the energy a run started with
    (the potential energy left out: its datum is arbitrary) plus what entered; the scale
    of the balance's relative error (the same as simulation.energy.EnergyRecorder.final)."""
    first = [float(np.asarray(table[c], float)[0]) for c in ("kinetic_J", "internal_J")]
    start = sum(first) + float(np.asarray(table["hourglass_J"], float)[0])
    ends = [
        abs(float(np.asarray(table[c], float)[-1])) for c in ("explosive_work_J", "external_work_J")
    ]
    return abs(start) + sum(ends)
