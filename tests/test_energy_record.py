"""The energy balance a run records (simulation/energy.py, energy.csv, summary["energy"]):
each term recomputed independently from the snapshot files, the balance closing in a
closed elastic block, in a pulse-loaded cavity with transmitting edges (explosive work in,
dashpots out) and with an FEM system, and a resumed run recording it bit for bit.

Tolerances are measured (this file's cases, one thread): elastic SPH block 4.4e-4 of
its energy over 4 ms; pulse cavity 1.2e-3 of the peak work of the load (3.5e-4 of the
final work at the end); FEM + SPH block 4.9e-4; SPH tied to an FEM far field 1.4e-2."""

from __future__ import annotations

import numpy as np
import pytest

from rockblast import open_run
from rockblast.analysis.energy import reference_energy
from rockblast.fem import FEMConfig, FEMSystem, box_quad
from rockblast.io.csv import read_history_csv
from rockblast.run import run
from rockblast.simulation import Simulation
from rockblast.simulation.energy import COLUMNS, EnergyRecorder, dashpot_force
from rockblast.sph import state as sph_state
from rockblast.verification.pulse_cavity import pulse_cavity
from rockblast.verification.setups import elastic_block, elastic_material


def _run(solver, t_end, interval, folder, **kw):
    rec = EnergyRecorder(solver)
    res = run(solver, t_end, interval, folder, progress=False, energy=rec, **kw)
    return rec, res


@pytest.fixture(scope="module")
def block(tmp_path_factory):
    folder = tmp_path_factory.mktemp("block")
    solver = elastic_block(n=16, v0=1.0).solver()
    rec, res = _run(solver, 4e-3, 4e-4, folder)
    return rec, res, folder


def test_terms_equal_their_recomputation_from_the_snapshots(block):
    """Kinetic Σ ½ m |v|² and internal Σ m e from each snapshot's arrays (read through
    open_run) equal the recorded terms at that time."""
    rec, res, folder = block
    r = open_run(folder)
    e = r.energy
    assert list(e) == list(COLUMNS) and e.units["kinetic_J"] == "J"
    assert len(e["time_s"]) == len(r.snapshots) == len(res.output_times)
    for k in range(len(r.snapshots)):
        s = r.snapshot(k)
        ke = 0.5 * np.sum(s["mass"] * np.sum(s["v"] ** 2, axis=1))
        ie = np.sum(s["mass"] * s["e"])
        assert e["time_s"][k] == s.attrs["time"]
        assert e["kinetic_J"][k] == pytest.approx(ke, rel=1e-12)
        assert e["internal_J"][k] == pytest.approx(ie, rel=1e-12, abs=1e-12 * ke)


def test_closed_elastic_block_conserves_its_energy(block):
    """No inputs, no boundaries: total = E(0) within 1e-3 (measured 4.4e-4) while a third
    of the kinetic energy turns into strain energy and back."""
    rec, res, folder = block
    cols, data = read_history_csv(folder / "energy.csv")
    d = dict(zip(cols, data.T, strict=True))
    e0 = d["total_J"][0]
    assert np.max(np.abs(d["total_J"] / e0 - 1.0)) < 1e-3
    assert np.max(d["internal_J"]) > 0.25 * e0  # the test is not trivially passed
    assert np.array_equal(d["error_J"], d["total_J"] - e0)
    fin = rec.final()
    assert fin["relative_error"] == pytest.approx(abs(d["error_J"][-1]) / e0)
    assert fin["reference_J"] == reference_energy(d) == e0  # all kinetic at the start
    assert fin["explosive_work_J"] == fin["boundary_J"] == 0.0


def test_pulse_cavity_balance_closes_with_load_work_and_dashpots(tmp_path):
    """A half-sine pressure pulse in a quarter cavity with Lysmer–Kuhlemeyer edges: the
    work of the pressure (∫ p A n·v dt) equals the energy in the rock plus what the
    dashpots absorbed: within 2.5e-3 of the peak work at every output (measured 1.2e-3,
    mid-pulse) and 1e-3 of the final work at the end (measured 3.5e-4)."""
    case = pulse_cavity(a=0.1, dx=0.05, extent=1.0, period=1e-3)
    rec, res = _run(case.solver(), 2e-3, 2e-4, tmp_path)
    t = rec.table()
    d = dict(zip(COLUMNS, t.T, strict=True))
    scale = np.max(np.abs(d["explosive_work_J"]))
    assert scale > 1e3 and d["boundary_J"][-1] > 0.1 * d["explosive_work_J"][-1]
    assert np.max(np.abs(d["error_J"])) < 2.5e-3 * scale
    assert rec.final()["reference_J"] == reference_energy(d) == d["explosive_work_J"][-1]
    assert abs(d["error_J"][-1]) < 1e-3 * d["explosive_work_J"][-1]
    assert np.all(np.diff(d["boundary_J"]) >= 0.0)  # dashpots only absorb


def test_dashpot_force_is_the_solvers_dashpot():
    """dashpot_force equals m·a with a from sph.boundaries' NumPy dashpot twin."""
    from rockblast.sph.boundaries import viscous_forces_numpy

    case = pulse_cavity(a=0.1, dx=0.05, extent=1.0, period=1e-3)
    s = case.solver()
    st = s.state
    rng = np.random.default_rng(0)
    st.v[:] = rng.standard_normal(st.v.shape)
    st.damage[:] = rng.uniform(0.0, 0.5, st.n)
    acc = viscous_forces_numpy(
        st.v,
        st.rho,
        st.c,
        st.mass,
        st.mat,
        st.damage,
        st.flags,
        st.bnormal,
        st.barea,
        s.table.props,
    )
    rows = np.nonzero(st.flags & sph_state.VISCOUS)[0]
    assert rows.size > 10 and not np.any(acc[np.setdiff1d(np.arange(st.n), rows)])
    f = dashpot_force(s, rows, st.v[rows])
    np.testing.assert_allclose(f, st.mass[rows, None] * acc[rows], rtol=1e-12, atol=0.0)


def test_fem_terms_enter_the_balance(tmp_path):
    """An SPH block and an FEM block side by side in one simulation: the record holds the
    sum of both systems' kinetic, internal and hourglass energies (the FEM's recomputed
    from meshes.h5's nodal masses and velocities), and their total is conserved."""
    sph = elastic_block(n=10, v0=1.0).solver()
    mesh = box_quad((3.0, 0.0), (4.0, 1.0), (8, 8))
    v0 = np.zeros_like(mesh.x)
    v0[:, 0] = np.sin(np.pi * (mesh.x[:, 1] - 0.5))
    fem = FEMSystem(mesh, [elastic_material(1e7, 0.3, 1000.0)], FEMConfig(), v0=v0)
    fem.name = "fem"
    sim = Simulation([sph, fem])
    rec, res = _run(sim, 3e-3, 1e-3, tmp_path)
    d = open_run(tmp_path)
    e = d.energy
    for k in range(len(d.snapshots)):
        mesh_rec = d.meshes(k)["fem"]
        s = d.snapshot(k)
        ke_fem = 0.5 * np.sum(mesh_rec["mass"] * np.sum(mesh_rec["v"] ** 2, axis=1))
        ke_sph = 0.5 * np.sum(s["mass"] * np.sum(s["v"] ** 2, axis=1))
        assert e["kinetic_J"][k] == pytest.approx(ke_fem + ke_sph, rel=1e-12)
    fin = fem.energies()
    assert e["hourglass_J"][-1] == fin["hourglass"]
    assert e["internal_J"][-1] > fin["internal"] > 0.0
    assert np.max(np.abs(e["total_J"] / e["total_J"][0] - 1.0)) < 1e-3


def test_a_resumed_run_records_the_same_balance(tmp_path):
    case = pulse_cavity(a=0.1, dx=0.05, extent=1.0, period=1e-3)
    whole, _ = _run(case.solver(), 1e-3, 2e-4, tmp_path / "a")
    part = pulse_cavity(a=0.1, dx=0.05, extent=1.0, period=1e-3)
    _run(part.solver(), 1e-3, 2e-4, tmp_path / "b", max_steps=57)
    again = pulse_cavity(a=0.1, dx=0.05, extent=1.0, period=1e-3)
    resumed, _ = _run(again.solver(), 1e-3, 2e-4, tmp_path / "b", resume=True)
    assert np.array_equal(whole.table(), resumed.table())
    a = (tmp_path / "a" / "energy.csv").read_bytes()
    assert a == (tmp_path / "b" / "energy.csv").read_bytes()


def test_a_coupled_far_field_passes_energy_inside_the_balance(tmp_path):
    """A P-wave from SPH into an FEM far field through the ghost tie (no dashpots): the
    coupling's forces reach the FEM as external forces, and that work is energy moved
    between the systems, not an input. Half the energy crosses; the total holds within 2 %
    (measured 1.4 %), where counting the transfer as an input would miss by ~50 %."""
    from rockblast.verification.interface_wave import interface_wave

    case = interface_wave(L_s=0.4, L_f=0.3)
    case.x0 = 0.3
    fem = case.sim.system("fem")
    fem.dashpots.clear()
    rec, _ = _run(case.sim, 1.2e-4, 2e-5, tmp_path)
    d = dict(zip(COLUMNS, rec.table().T, strict=True))
    passed = fem.energies()["external"]
    assert passed > 0.3 * d["total_J"][0]
    assert np.all(d["external_work_J"] == 0.0)
    assert np.max(np.abs(d["error_J"])) < 0.02 * d["total_J"][0]
