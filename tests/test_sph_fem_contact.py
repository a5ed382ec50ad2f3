"""Penalty contact of SPH particles on FEM faces (simulation/contact.py): momentum is
exchanged exactly, a block bounces off and leaves (no tension), it does not sink into the
surface, the energy is booked, Coulomb friction stops a sliding block at μg, and a resumed
run repeats the contact bit for bit."""

import numpy as np
import pytest

from rockblast.errors import InputError
from rockblast.fem.mesh import box_quad
from rockblast.fem.system import FEMConfig, FEMSystem
from rockblast.simulation import Simulation
from rockblast.simulation.contact import PenaltyContact
from rockblast.simulation.energy import COLUMNS, EnergyRecorder
from rockblast.sph.solver import SPHConfig, SPHSolver
from rockblast.verification.interface_wave import (
    interface_wave,
    run_interface_wave,
    spring_interface_pulse,
)
from rockblast.verification.setups import elastic_material, lattice, make_state

E, NU, RHO, DX = 2e7, 0.25, 2000.0, 0.05  # a soft solid: c_p ≈ 110 m/s, dt ≈ 0.2 ms


def block_on_slab(v0=(0.0, -1.0), gravity=(), mu=0.0, fixed_slab=False, zeta=0.1):
    """A 6 × 6 SPH block resting on (just touching) a 2 m × 0.2 m FEM slab at y = 0."""
    mat = elastic_material(E, NU, RHO)
    x = lattice([-0.15, 0.0], [0.15, 0.3], DX)
    st = make_state(x, DX, RHO, v=np.tile(np.asarray(v0, float), (x.shape[0], 1)))
    sph = SPHSolver(st, [mat], SPHConfig(gravity=tuple(gravity)))
    mesh = box_quad((-1.0, -0.2), (1.0, 0.0), (40, 4))
    fem = FEMSystem(mesh, [mat], FEMConfig(gravity=tuple(gravity)))
    if fixed_slab:
        fem.fix("ymin")
    contact = PenaltyContact(sph, fem, friction=mu, damping_ratio=zeta)
    return Simulation([sph, fem], [contact]), sph, fem, contact


def momentum(sph, fem):
    return sph.energies()["momentum"] + (fem.mass[:, None] * fem.v).sum(axis=0)


def run_to(sim, t_end, each=None):
    while sim.time < t_end:
        sim.step(min(sim.stable_dt(), t_end - sim.time))
        if each is not None:
            each()


def test_impact_on_a_free_slab_exchanges_momentum_exactly_and_the_two_part():
    sim, sph, fem, contact = block_on_slab()
    p0 = momentum(sph, fem)
    drift = [0.0]

    def watch():
        drift[0] = max(drift[0], float(np.abs(momentum(sph, fem) - p0).max()))

    run_to(sim, 0.03, watch)
    assert drift[0] < 1e-9 * np.abs(p0).max()  # the contact's forces are equal and opposite
    # the slab took most of the momentum and runs ahead of the block: no tension holds them
    v_block = sph.energies()["momentum"][1] / sph.state.mass.sum()
    v_slab = float((fem.mass * fem.v[:, 1]).sum() / fem.mass.sum())
    assert v_slab < v_block < 0.0 and contact.active == 0


def test_a_block_bounces_off_a_fixed_slab_without_sinking_into_it():
    """Rebound below the impact speed (the dashpot and the block's ringing keep some), above
    half of it (ζ = 0.1 alone would keep e = exp(−πζ/√(1 − ζ²)) = 0.73 of a rigid block), and
    the bottom particles never sink by more than 0.2 dx past their contact radius."""
    sim, sph, fem, contact = block_on_slab(fixed_slab=True)
    bottom = sph.state.x[:, 1] < DX
    gaps = []
    run_to(sim, 0.03, lambda: gaps.append(sph.state.x[bottom, 1].min() - 0.5 * DX))
    v_out = sph.energies()["momentum"][1] / sph.state.mass.sum()
    assert 0.5 < v_out < 1.0 and contact.active == 0
    assert min(gaps) > -0.2 * DX and gaps[-1] > 0.0


def test_energy_of_a_bounce_is_booked():
    """Kinetic + internal of both systems + the contact's stored and dissipated energy is
    the initial kinetic energy, up to the SPH and FEM step errors (2 %)."""
    sim, sph, fem, contact = block_on_slab(fixed_slab=True)
    e0 = sph.energies()["total"] + fem.energies()["balance"]
    worst = [0.0]

    def watch():
        e = sph.energies()["total"] + fem.energies()["kinetic"] + fem.energies()["internal"]
        e += fem.energies()["hourglass"] + contact.stored + contact.dissipated
        worst[0] = max(worst[0], abs(e - e0) / e0)

    run_to(sim, 0.03, watch)
    assert contact.dissipated > 0.0 and worst[0] < 0.02


def test_a_block_moving_away_feels_nothing():
    sim, sph, fem, contact = block_on_slab(v0=(0.3, 1.0))
    p_sph = sph.energies()["momentum"].copy()
    run_to(sim, 0.01)
    np.testing.assert_allclose(sph.energies()["momentum"], p_sph, rtol=1e-12)
    assert np.abs(fem.v).max() < 1e-10 and contact.active == 0  # the slab: round-off only


@pytest.mark.parametrize("mu", [0.3, 0.6])
def test_coulomb_friction_decelerates_a_sliding_block_at_mu_g(mu):
    """A block on a fixed slab under gravity is set sliding at 1 m/s: it slows at μg (a line
    fitted over the middle of its slide, which spans several periods of the block bouncing
    on its contact, so that the mean normal force is its weight) within 3 %, and stops."""
    g, v0 = 9.81, 1.0
    sim, sph, fem, contact = block_on_slab(
        v0=(0.0, 0.0), gravity=(0.0, -g), mu=mu, fixed_slab=True, zeta=0.7
    )
    run_to(sim, 0.03)
    sph.state.v[:] = (v0, 0.0)
    m = sph.state.mass
    t0, t, vx, xc = sim.time, [], [], []

    def watch():
        t.append(sim.time - t0)
        vx.append(sph.energies()["momentum"][0] / m.sum())
        xc.append(float(np.dot(m, sph.state.x[:, 0]) / m.sum()))

    t_stop = v0 / (mu * g)
    run_to(sim, t0 + 1.3 * t_stop, watch)
    t, vx = np.array(t), np.array(vx)
    sel = (t > 0.2 * t_stop) & (t < 0.7 * t_stop)
    decel = -np.polyfit(t[sel], vx[sel], 1)[0]
    assert decel == pytest.approx(mu * g, rel=0.03)
    slide = np.array(xc) - xc[0]
    assert slide[-1] == pytest.approx(v0**2 / (2 * mu * g), rel=0.05)
    assert np.ptp(slide[t > 1.1 * t_stop]) < 0.01 * slide[-1]


def test_resumed_contact_repeats_bit_for_bit():
    sim, sph, fem, contact = block_on_slab(v0=(0.5, -1.0), mu=0.4)
    run_to(sim, 0.004)
    saved = sim.get_state()
    run_to(sim, 0.01)
    want = sph.state.x.copy()
    again, sph2, _, _ = block_on_slab(v0=(0.5, -1.0), mu=0.4)
    again.set_state(saved)
    run_to(again, 0.01)
    assert np.array_equal(sph2.state.x, want)


def test_bad_contact_parameters_are_named():
    for kwargs, field in [
        ({"friction": -0.1}, "contact.friction"),
        ({"penalty_scale": 0.0}, "contact.penalty_scale"),
        ({"damping_ratio": 2.0}, "contact.damping_ratio"),
        ({"faces": [[0, 999]]}, "contact.faces"),
    ]:
        sim, sph, fem, _ = block_on_slab()
        with pytest.raises(InputError) as err:
            PenaltyContact(sph, fem, **kwargs)
        assert err.value.field == field


def test_the_energy_record_books_the_contact():
    """The run's energy record (simulation/energy.py) closes over a bounce with the
    contact's stored and dissipated energy in ``contact_J``: without that column the
    balance would be off by the dashpot's heat and the springs (ζ = 0.1: measured 9.9 % of
    the impact energy at the end)."""
    sim, sph, fem, contact = block_on_slab(fixed_slab=True)
    rec = EnergyRecorder(sim)
    rec.start(sim)
    rec.record(sim)
    while sim.time < 0.03:
        dt = min(sim.stable_dt(), 0.03 - sim.time)
        rec.before_step(sim, dt)
        sim.step(dt)
        rec.after_step(sim, dt)
        if sim.step_count % 20 == 0:
            rec.record(sim)
    rec.record(sim)
    tab = rec.table()
    col = {c: j for j, c in enumerate(COLUMNS)}
    e_ref = tab[0, col["kinetic_J"]]
    worst = float(np.abs(tab[:, col["error_J"]]).max()) / e_ref
    assert worst < 0.02  # measured 0.72 %: the SPH and FEM step errors
    assert tab[-1, col["contact_J"]] == pytest.approx(contact.stored + contact.dissipated)
    assert tab[-1, col["contact_J"]] > 2.0 * worst * e_ref  # the booking matters


# --- a P-wave through the contact: a linear spring-and-dashpot interface ----------------


@pytest.fixture(scope="module")
def contact_waves():
    """The tied strip (the reference) and the contact strip at penalty scales 1 and 0.1;
    the mesh is longer than the tie test's so the dashpots at its end see nothing."""
    runs = {"tie": run_interface_wave(interface_wave(L_f=2.0))}
    for fs in (1.0, 0.1):
        case = interface_wave(L_f=2.0, coupling="contact", penalty_scale=fs)
        st = case.sim.system("sph").state
        out = run_interface_wave(case)
        # the contact's specific stiffness κ = k/A = f_s ρ c²/r, r = ½dx (contact.py)
        out["kappa"] = fs * st.rho[0] * st.c[0] ** 2 / (0.5 * case.meta["dx"])
        out["Z"] = st.rho[0] * case.c_p
        runs[fs] = out
    return runs


def _predicted_peak(runs, fs):
    """The tied run's transmitted record passed through the spring interface's T(ω): the
    FEM's own dispersion between the interface and the probe is in both records."""
    tie = runs["tie"]
    t = np.linspace(tie["times_s"][0], tie["times_s"][-1], tie["times_s"].size)
    v = np.interp(t, tie["times_s"], tie["transmitted"])
    r = runs[fs]
    pred = spring_interface_pulse(t, v, r["Z"], r["kappa"])
    return pred.max() / v.max(), r["transmitted_peak"] / tie["transmitted_peak"]


def test_contact_transmits_a_pulse_as_a_spring_interface(contact_waves):
    """Closed form: T(ω) = 1/(1 + iωZ/2κ) (Schoenberg 1980). Measured/predicted transmitted
    peaks: −1.8 % at f_s = 1 and −2.8 % at f_s = 0.1 (the pulse is 20 dx long); the ~2 %
    at both scales is the particles' free surface at the contact (no ghosts), so the ratio
    of the two runs follows the closed form closer (measured −1.0 %)."""
    pred_1, got_1 = _predicted_peak(contact_waves, 1.0)
    pred_01, got_01 = _predicted_peak(contact_waves, 0.1)
    assert got_1 == pytest.approx(pred_1, rel=0.03)
    assert got_01 == pytest.approx(pred_01, rel=0.035)
    assert got_01 / got_1 == pytest.approx(pred_01 / pred_1, rel=0.015)
    assert pred_01 < 0.92  # the soft contact is a real filter, not a tie


def test_momentum_through_the_contact_interface_is_exact(contact_waves):
    for fs in (1.0, 0.1):
        r = contact_waves[fs]
        assert r["momentum_change"] < 1e-9 * r["momentum_scale"]
