"""Energy conservation with damage models that limit the tensile pressure (RHT, JH-2).

The defect (docs/output.md, "Measured closure"): in a pulse-loaded cavity of
``kalatongke_ore`` the recorded internal energy grew beyond the work put in, 19 % of the
peak load work at 0.8 ms. Cause: the energy update's pressure predictor p* skipped the
model's tensile limit, so wherever RHT held the pressure at p_t*·fc (−2.9 MPa for this
ore) the work ½(pⁿ + p*) tr D was booked with the EOS tension K tr ε (−15 to −42 MPa) instead
of the limited pressure the forces act with (materials/point_update.py). Energy came
back on recompression, so the runs ended near 2 %; the mechanics felt it only through the
EOS term B0 ρ0 e (invisibly here, a 4 % longer throw in the Kalatongke section).

Two checks that fail with the old update:

* one material point (the update every solver calls) along a uniaxial-strain expansion
  and recompression: Δe equals the work of the stresses it returned,
  Σ dt ½(σⁿ + σⁿ⁺¹):D/ρ½ (the leapfrog's work), to round-off. Old update, kalatongke:
  Δe = 1.31 J/kg for 0.035 J/kg of work;
* the pulse cavity's energy balance (simulation/energy.py) closes with RHT rock as it
  does with elastic rock: the same 2.5e-3 of the peak load work that
  tests/test_energy_record.py allows the elastic cavity (the scheme's own closure:
  1.2e-3 measured there). Measured now: kalatongke 7.4e-4, el_aljibe 5.4e-4 (old:
  0.19 and 5.3e-4).
"""

from __future__ import annotations

import numpy as np
import pytest

from rockblast.materials.eos.linear import LinearEOS
from rockblast.materials.library import get_material
from rockblast.materials.point_update import material_point_update
from rockblast.materials.strength.jh2 import JH2Params
from rockblast.materials.table import (
    BURN_1MVCJ,
    BURN_BETA,
    BURN_D,
    P_MIN,
    RHO0,
    MaterialTable,
    SolverMaterial,
)
from rockblast.run import run
from rockblast.simulation.energy import COLUMNS, EnergyRecorder
from rockblast.verification.pulse_cavity import pulse_cavity

VOIGT_WEIGHT = np.array([1.0, 1.0, 1.0, 2.0, 2.0, 2.0])  # σ:D with tensor shear components


def _jh2_rock():
    """A JH-2 rock (granite-like constants, Johnson & Holmquist 1994 form) with T = 10 MPa."""
    jh = JH2Params(
        density=2650.0,
        shear_modulus=30e9,
        a=0.9,
        n=0.6,
        tensile_strength=10e6,
        hel=5e9,
        p_hel=2e9,
        k1=50e9,
        b=0.3,
        m=0.6,
        c=0.005,
        d1=0.005,
        d2=0.7,
    )
    return SolverMaterial("jh2", LinearEOS(rho0=2650.0, K=50e9), jh)


def _material(name):
    return _jh2_rock() if name == "jh2" else get_material(name)


def drive_point(material, rates, dt=1e-7):
    """Step one point of ``material`` through the strain rates ``rates`` (Voigt rows, tensor
    shears) with the solvers' update; returns (Δe, work, min p) with work the sum of
    dt ½(σⁿ + σⁿ⁺¹):D/ρ½ over the stresses the update returned (σ = S − pI), and the
    largest |σ:D| dt/ρ summed (the scale of the round-off)."""
    t = MaterialTable([material])
    pr = t.props[0]
    S, sv, spin = np.zeros(6), np.zeros(max(t.nsv, 1)), np.zeros(3)
    rho, e, p, eps_p, dmg = pr[RHO0], 0.0, 0.0, 0.0, 0.0
    work = gross = 0.0
    p_min = 0.0
    for rate in np.asarray(rates, float):
        rho_new = rho * np.exp(-dt * rate[:3].sum())
        rho_mid = 0.5 * (rho + rho_new)
        sig_old = S.copy()
        sig_old[:3] -= p
        e, p, _c, _f, dmg, dep, _w = material_point_update(
            dt,
            0.0,
            rate,
            spin,
            rho_new,
            rho_mid,
            0.0,
            S,
            sv,
            e,
            p,
            eps_p,
            dmg,
            0.0,
            0.0,
            1.0,
            t.eos_id[0],
            t.eos_par[0],
            t.strength_id[0],
            t.strength_par[0],
            t.failure_id[0],
            t.failure_par[0],
            pr[P_MIN],
            pr[BURN_BETA],
            pr[BURN_D],
            pr[BURN_1MVCJ],
            pr[RHO0],
        )
        eps_p += dep
        sig = S.copy()
        sig[:3] -= p
        dw = dt * float(np.sum(VOIGT_WEIGHT * 0.5 * (sig_old + sig) * rate)) / rho_mid
        work += dw
        gross += abs(dw)
        p_min = min(p_min, p)
        rho = rho_new
    return e, work, gross, p_min


def _there_and_back(rate, n=2000):
    return [rate] * n + [[-r for r in rate]] * n


@pytest.mark.parametrize("name", ["kalatongke_ore", "el_aljibe_rock", "jh2"])
@pytest.mark.parametrize(
    "path",
    [
        [10.0, 0.0, 0.0, 0.0, 0.0, 0.0],  # uniaxial strain: tension limit, then damage
        [3.0, 3.0, 3.0, 0.0, 0.0, 0.0],  # hydrostatic: the tension limit alone
        [10.0, -10.0, 0.0, 0.0, 0.0, 0.0],  # pure shear: return map and damage
        [-10.0, 0.0, 0.0, 0.0, 0.0, 0.0],  # uniaxial compression
    ],
    ids=["uniaxial-tension", "hydrostatic-tension", "shear", "uniaxial-compression"],
)
def test_point_energy_is_the_work_of_the_returned_stresses(name, path):
    """Δe = Σ dt ½(σⁿ + σⁿ⁺¹):D/ρ½ to 1e-9 of the gross work Σ|…| (round-off of 4000
    steps; measured ≤ 1e-11), over 2e-4 of strain out and back at dt = 1e-7 s. The old
    update broke it for kalatongke_ore by 1.27 J/kg (36 times the work) in uniaxial
    tension and 0.017 J/kg in hydrostatic tension."""
    e, work, gross, p_min = drive_point(_material(name), _there_and_back(path))
    assert gross > 0.0
    assert abs(e - work) <= 1e-9 * gross
    if path[1] >= 0.0 and sum(path[:3]) > 0.0:  # the tension paths reach the tensile limit
        assert p_min > -50e6


@pytest.mark.parametrize(
    "rock, tol", [("kalatongke_ore", 2.5e-3), ("el_aljibe_rock", 2.5e-3), (None, 2.5e-3)]
)
def test_pulse_cavity_energy_closes_with_rht_rock(tmp_path, rock, tol):
    """50 MPa half-sine pulse (1 ms) on a 0.1 m cavity, dx = a/2, L = 10a, to 2 ms: the
    load work equals kinetic + internal energy + what the dashpots absorbed within 2.5e-3
    of the peak load work at every output, the elastic cavity's tolerance
    (tests/test_energy_record.py). kalatongke_ore: 0.19 before the fix, 7.4e-4 after; the
    rock flows plastically (the test is not trivial: plastic work ≥ 30 % of the input)."""
    case = pulse_cavity(a=0.1, dx=0.05, extent=1.0, period=1e-3, peak=50e6, rock=rock)
    solver = case.solver()
    rec = EnergyRecorder(solver)
    run(solver, 2e-3, 2e-4, tmp_path, progress=False, energy=rec)
    d = dict(zip(COLUMNS, rec.table().T, strict=True))
    scale = np.max(np.abs(d["explosive_work_J"]))
    assert scale > 1e3
    assert np.max(np.abs(d["error_J"])) < tol * scale
    if rock is not None:
        assert d["plastic_J"][-1] > 0.3 * d["explosive_work_J"][-1]
