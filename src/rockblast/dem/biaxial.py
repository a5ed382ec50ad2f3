"""Biaxial test of a disc assembly between servo walls: the confined strength of a bonded
rock, and the peak and critical-state friction angles of a loose granular one (the muck
pile's discs).

The specimen sits in a :class:`rockblast.dem.servo.ServoBox` at the isotropic stress σ3
(settled first). Then the bottom and top walls become platens driven towards each other at
a constant speed (strain control; frictionless, as the box's walls are), while the side
walls keep servoing σ3 — the biaxial test of Potyondy & Cundall (2004, IJRMMS 41:1329,
§3.2) and of granular DEM studies (e.g. Estrada, Taboada & Radjaï 2008, Phys. Rev. E
78:021301). Axial stress σ1 is the platens' mean wall stress; the axial strain is read on
the specimen, from the mean height of the discs within 2 r_max of each platen at the start
of loading (as a strain gauge would: the walls' own contact springs are not the rock's).
The mobilised friction angle is

    sin φ = (σ1 − σ3)/(σ1 + σ3)                      (Mohr–Coulomb, cohesionless)

at the peak (φ_peak) and, averaged over the last quarter of the strain, at the critical
(steady) state φ_cs, the friction angle a loose slope of the material stands at:
Coulomb's infinite-slope condition tan β ≤ tan φ (e.g. Santamarina & Cho 2004, "Soil
behaviour: the role of particle shape", Advances in Geotechnical Engineering 1:604; the
angle of repose of a cohesionless material close to its critical-state friction angle).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rockblast.dem.servo import ServoBox, settle
from rockblast.errors import InputError


@dataclass(frozen=True)
class BiaxialResult:
    """Stresses in Pa (compression positive); ``strain``, ``axial``, ``lateral``: the
    samples (axial strain, σ1, the side walls' mean stress)."""

    confinement: float
    peak_axial: float
    peak_strain: float
    peak_friction_deg: float
    critical_friction_deg: float
    confinement_error: float  # largest |σ_lateral − σ3|/σ3 up to 90 % of the peak
    modulus: float  # Pa, secant slope of σ1 − σ3 over the strain, 25–50 % of the peak
    strain: np.ndarray
    axial: np.ndarray
    lateral: np.ndarray
    steps: int


def friction_angle(sigma1, sigma3) -> np.ndarray:
    """Mobilised friction angle (deg) asin((σ1 − σ3)/(σ1 + σ3)) (module docstring)."""
    s1, s3 = np.asarray(sigma1, float), np.asarray(sigma3, float)
    return np.degrees(np.arcsin(np.clip((s1 - s3) / (s1 + s3), -1.0, 1.0)))


def biaxial(system, servo: ServoBox, rate: float, max_strain=0.2, drop=None, chunk=100,
            settle_tol=0.02, settle_steps=40000) -> BiaxialResult:  # fmt: skip
    """Settle ``system`` (a DEMSystem or BondedDEMSystem carrying ``servo`` among its
    loads, at the isotropic target σ3), then drive the platens at the axial strain rate
    ``rate`` (1/s) to ``max_strain``, or until σ1 falls below ``drop`` × its peak (a
    brittle rock) when ``drop`` is given (module docstring)."""
    if servo not in system.loads:
        raise InputError("servo", None, "the system must carry the servo box among its loads")
    sigma3 = float(servo.target[0])
    if not (sigma3 > 0 and np.allclose(servo.target, sigma3)):
        raise InputError("servo.target", servo.target.tolist(), "must be one σ3 > 0")
    if not (rate > 0 and 0 < max_strain < 0.5):
        raise InputError("rate", rate, "a positive strain rate to a strain in (0, 0.5)")
    steps = settle(system, servo, tol=settle_tol, max_steps=settle_steps)
    h0 = servo.pos[3] - servo.pos[2]
    x, rmax = system.state.x, float(system.state.r.max())
    top, bottom = x[:, 1] > servo.pos[3] - 2 * rmax, x[:, 1] < servo.pos[2] + 2 * rmax
    gauge = x[top, 1].mean() - x[bottom, 1].mean()
    servo.drive((2, 3), 0.5 * rate * h0)
    dt = system.stable_dt()
    strain, axial, lateral = [], [], []
    while True:
        system.advance(chunk, dt)
        steps += chunk
        strain.append(1.0 - (x[top, 1].mean() - x[bottom, 1].mean()) / gauge)
        axial.append(0.5 * (servo.sigma[2] + servo.sigma[3]))
        lateral.append(0.5 * (servo.sigma[0] + servo.sigma[1]))
        peak = max(axial)
        if strain[-1] >= max_strain or (drop is not None and axial[-1] < drop * peak):
            break
    strain, axial, lateral = np.array(strain), np.array(axial), np.array(lateral)
    k = int(np.argmax(axial))
    late = strain >= strain[-1] - 0.25 * strain[-1]
    phi = friction_angle(axial, lateral)
    q, qk = axial - sigma3, axial[k] - sigma3
    rising = np.arange(strain.size) <= k
    held = rising & (q <= 0.9 * qk)
    win = rising & (q >= 0.25 * qk) & (q <= 0.5 * qk)
    modulus = float(np.polyfit(strain[win], q[win], 1)[0]) if win.sum() >= 3 else math.nan
    return BiaxialResult(
        sigma3, float(axial[k]), float(strain[k]), float(phi[k]), float(np.mean(phi[late])),
        float(np.max(np.abs(lateral[held] - sigma3)) / sigma3), modulus, strain, axial,
        lateral, steps,
    )  # fmt: skip


def enclosing_box(x, r):
    """The servo box (x0, x1, y0, y1) just enclosing the discs (x, r)."""
    x, r = np.asarray(x, float), np.asarray(r, float)
    lo, hi = (x - r[:, None]).min(axis=0), (x + r[:, None]).max(axis=0)
    return (float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1]))


def inertial_number(rate: float, diameter: float, density: float, pressure: float) -> float:
    """I = ε̇ d √(ρ/P) (GDR MiDi 2004, Eur. Phys. J. E 14:341): below ~10⁻³ a granular
    flow is quasi-static, its friction rate-independent."""
    return float(rate * diameter * math.sqrt(density / pressure))


__all__ = ["BiaxialResult", "biaxial", "friction_angle", "enclosing_box", "inertial_number"]
