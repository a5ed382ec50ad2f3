"""SPH near field tied to an FEM far field through ghost particles (simulation/ghosts.py):
patch test, a P-wave through the interface, momentum, resume, set-up errors."""

import numpy as np
import pytest

from rockblast.errors import InputError
from rockblast.run import run
from rockblast.simulation import Simulation
from rockblast.simulation.ghosts import GhostTie
from rockblast.sph.state import GHOST
from rockblast.verification.interface_wave import interface_wave, run_interface_wave

E, NU, RHO = 50e9, 0.25, 2700.0


def _uniform_uniaxial_stress(case, eps=-1e-5):
    """Every SPH particle and element at the stress of a uniform strain ε_xx."""
    K, G = E / (3 * (1 - 2 * NU)), E / (2 * (1 + NU))
    p, sxx, syy = -K * eps, 4 / 3 * G * eps, -2 / 3 * G * eps
    sph, fem = case.sim.system("sph"), case.sim.system("fem")
    st = sph.state
    for S, pp in ((st.S, st.p), (fem.S, fem.p)):
        S[:] = 0.0
        S[:, 0], S[:, 1], S[:, 2] = sxx, syy, syy
        pp[:] = p
    st.rho[:] = fem.rho[:] = RHO * (1 + p / K)
    fem.sig[:] = fem.S
    fem.sig[:, :3] -= p
    sph._eos()
    tie = case.sim.couplings[0]
    tie.after_update(0.0)
    sph.forces(0.0)
    fem.forces(0.0)
    tie.after_forces(0.0)
    return sxx - p, sph, fem, tie


def test_patch_uniform_stress_is_in_equilibrium_across_the_interface():
    """Under uniform stress nothing may move: free particles and FEM nodes behind the
    interface feel no force; the interface nodes carry σ·H from the SPH side to within
    the kernel's discrete normalisation (measured 1.05 %)."""
    case = interface_wave(L_s=0.3, L_f=0.3, v0=0.0)
    case.sim.system("fem").dashpots.clear()
    sigma, sph, fem, tie = _uniform_uniaxial_stress(case)
    st = sph.state
    L_s, H = case.meta["L_s"], case.meta["H"]
    # the far ends (x = 0 and the FEM's x max) are free surfaces: look between them
    free = ((st.flags & GHOST) == 0) & (st.x[:, 0] > 0.5 * L_s)
    scale = abs(sigma) / (RHO * case.meta["dx"])  # acceleration of a cell under σ/dx
    assert np.abs(st.acc[free]).max() < 1e-9 * scale
    assert tie.reaction()[0] == pytest.approx(-sigma * H, rel=0.02)
    inner = (fem.x[:, 0] > L_s + 1e-9) & (fem.x[:, 0] < L_s + 0.5 * case.meta["L_f"])
    assert np.abs(fem.force[inner, 0]).max() < 1e-9 * abs(sigma) * H  # y: held by the rollers
    edge = np.abs(fem.x[:, 0] - L_s) < 1e-9
    assert abs(fem.force[edge, 0].sum()) < 0.02 * abs(sigma) * H


@pytest.fixture(scope="module")
def wave_runs():
    out = {}
    for hom in (True, False):
        case = interface_wave(homogeneous=hom)
        if not hom:
            case.sim.system("fem").dashpots.clear()  # a closed system for the momentum
        out[hom] = run_interface_wave(case)
    return out


def test_p_wave_crosses_the_interface_without_reflection(wave_runs):
    """Reflected amplitude < 3 % of the incident (measured 1.0 %; SPH alone 0.04 %)."""
    r = wave_runs[False]
    assert r["reflected_peak"] < 0.03 * r["incident_peak"]
    assert wave_runs[True]["reflected_peak"] < 0.003 * r["incident_peak"]


def test_arrival_beyond_the_interface_as_in_homogeneous_rock(wave_runs):
    """Peak arrival in the FEM within 1 % of the all-SPH run (measured +0.3 %) and within
    2 % of (x_t − x0)/c_p (measured +1.1 %; the all-SPH run +0.85 %)."""
    c, h = wave_runs[False], wave_runs[True]
    assert c["arrival_s"] == pytest.approx(h["arrival_s"], rel=0.01)
    assert c["arrival_s"] == pytest.approx(c["arrival_exact_s"], rel=0.02)


def test_momentum_across_the_interface_conserved_to_round_off(wave_runs):
    r = wave_runs[False]
    assert r["momentum_change"] < 1e-9 * r["momentum_scale"]


@pytest.fixture(scope="module")
def wave_runs_3d():
    """The same wave in a square prism of 4 × 4 particles, tied to hexes (shorter than the
    2D strip, for time: 1,600 particles + 160 hexes, 281 steps; the transmission probe
    0.2 m into the mesh)."""
    out = {}
    for hom in (True, False):
        case = interface_wave(dim=3, L_s=1.0, L_f=0.4, layers=4, homogeneous=hom)
        if not hom:
            case.sim.system("fem").dashpots.clear()
        out[hom] = run_interface_wave(case)
    return out


# validation tier (≈ 45 s with a cold compile cache); the 2D tie is checked by default
@pytest.mark.validation
def test_p_wave_crosses_a_3d_interface_to_hexes(wave_runs_3d):
    """3D tie (ghosts in hexes, bilinear faces): reflected amplitude < 3 % of the incident
    (measured 1.3 %; SPH alone 0.09 %), peak arrival within 1 % of the all-SPH run
    (measured −0.01 %; both +3.1 % behind (x_t − x0)/c_p, the 3D pulse's spreading at
    10 spacings wide), momentum to round-off (measured 1.7e-11 of its scale)."""
    c, h = wave_runs_3d[False], wave_runs_3d[True]
    assert c["reflected_peak"] < 0.03 * c["incident_peak"]
    assert h["reflected_peak"] < 0.003 * c["incident_peak"]
    assert c["arrival_s"] == pytest.approx(h["arrival_s"], rel=0.01)
    assert c["momentum_change"] < 1e-9 * c["momentum_scale"]


def test_coupled_resume_is_bit_identical(tmp_path):
    """Checkpoint the two systems through the run loop, resume in a fresh simulation."""

    def make():
        case = interface_wave(L_s=0.4, L_f=0.3)
        case.x0 = 0.3
        return case.sim

    end, every = 6e-5, 2e-5
    full = make()
    run(full, end, every, tmp_path / "full", progress=False)
    cut = make()
    first = run(cut, end, every, tmp_path / "cut", progress=False, max_steps=25)
    assert not first.completed
    fresh = make()
    second = run(fresh, end, every, tmp_path / "cut", progress=False, resume=True)
    assert second.completed
    for name in ("sph", "fem"):
        a, b = full.system(name).fields(), fresh.system(name).fields()
        for k in ("x", "v", "rho", "stress"):
            assert np.array_equal(a[k], b[k]), (name, k)


def test_ghosts_outside_the_mesh_are_a_named_error():
    case = interface_wave(L_s=0.3, L_f=0.3)
    sph, fem = case.sim.system("sph"), case.sim.system("fem")
    st = sph.state
    ghost = (st.flags & GHOST) != 0
    st.x[np.nonzero(ghost)[0][0], 0] += 5.0  # one ghost far beyond the far field
    with pytest.raises(InputError, match="outside every element"):
        GhostTie(sph, fem)


def test_no_ghosts_is_a_named_error():
    case = interface_wave(L_s=0.3, L_f=0.3)
    sph, fem = case.sim.system("sph"), case.sim.system("fem")
    sph.state.flags[:] &= ~GHOST
    with pytest.raises(InputError, match="no SPH ghost"):
        Simulation([sph, fem], [GhostTie(sph, fem)])


def test_mesh_snapshots_beside_the_particles_open_in_vtk(tmp_path):
    """A coupled run writes the FEM mesh (meshes.h5) into the same XDMF time series as the
    particles; VTK's XDMF reader gives, at every time, the particles and the quads with
    the element stress and the node velocity as written; a resume keeps them in step."""
    import vtkmodules.vtkIOXdmf2 as xdmf2
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkCommonExecutionModel import vtkStreamingDemandDrivenPipeline as Pipe

    from rockblast.io.hdf5 import list_meshes

    first = interface_wave(L_s=0.3, L_f=0.3)
    run(first.sim, 4e-5, 1e-5, tmp_path, progress=False, max_steps=30)  # stops mid-run
    case = interface_wave(L_s=0.3, L_f=0.3)
    fem = case.sim.system("fem")
    res = run(case.sim, 4e-5, 1e-5, tmp_path, progress=False, resume=True)
    meshes = list_meshes(tmp_path / "meshes.h5")
    assert sorted(meshes) == list(range(len(res.output_times)))
    reader = xdmf2.vtkXdmfReader()
    reader.SetFileName(str(res.xdmf))
    reader.UpdateInformation()
    times = list(reader.GetOutputInformation(0).Get(Pipe.TIME_STEPS()))
    assert times == res.output_times
    reader.UpdateTimeStep(times[-1])
    out = reader.GetOutputDataObject(0)
    blocks = [out.GetBlock(k) for k in range(out.GetNumberOfBlocks())]
    quads = next(
        b for b in blocks if b.GetNumberOfCells() == fem.conn.shape[0] and b.GetCellType(0) == 9
    )  # VTK_QUAD
    parts = next(b for b in blocks if b is not quads)
    assert parts.GetNumberOfPoints() == case.sim.system("sph").state.n
    f = fem.fields()
    assert np.array_equal(vtk_to_numpy(quads.GetPoints().GetData())[:, :2], f["x"])
    assert np.array_equal(vtk_to_numpy(quads.GetPointData().GetArray("v"))[:, :2], f["v"])
    cd = quads.GetCellData()
    for c, comp in enumerate(("xx", "yy", "zz", "xy", "yz", "zx")):
        got = vtk_to_numpy(cd.GetArray(f"stress_{comp}")).ravel()
        assert np.array_equal(got, f["stress"][:, c]), comp
    assert np.array_equal(vtk_to_numpy(cd.GetArray("damage")), f["damage"])
