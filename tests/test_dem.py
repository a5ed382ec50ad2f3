"""The disc DEM against closed forms: restitution of a dropped disc, Coulomb sliding on an
incline, momentum and energy bookkeeping of a collision (docs/dem.md)."""

import math

import numpy as np
import pytest

from rockblast.ballistics import GroundProfile
from rockblast.dem import ContactParams, DEMSystem, chain, discs, ground, settle
from rockblast.errors import InputError

G = 9.81
RHO = 2700.0


def _contact_velocities(system):
    """Vertical velocity just before the first wall contact and just after it ends."""
    dt = system.stable_dt()
    v_in = None
    while True:
        v_prev = float(system.state.v[0, 1])
        system.step(dt)
        touching = system.wall_keys.size > 0
        if touching and v_in is None:
            v_in = v_prev
        if v_in is not None and not touching:
            return v_in, float(system.state.v[0, 1])


@pytest.mark.parametrize("e", [0.3, 0.5, 0.8])
def test_dropped_disc_rebounds_with_its_restitution(e):
    # stiff enough that gravity changes the speed by < 0.3 % during the contact
    # dropped from 0.5 m: released 2 mm above the floor with the fall's speed √(2gh)
    h, gap = 0.5, 0.002
    st = discs([[0.0, 0.1 + gap]], 0.1, RHO, v=[[0.0, -math.sqrt(2 * G * (h - gap))]])
    p = ContactParams(kn=1e9, restitution=e, friction=0.5)
    system = DEMSystem(st, p, ground(GroundProfile.flat(0.0)), dt_fraction=1 / 50)
    v_in, v_out = _contact_velocities(system)
    assert v_in == pytest.approx(-math.sqrt(2 * G * h), rel=1e-3)
    assert -v_out / v_in == pytest.approx(e, rel=0.02)


def _incline(theta_deg, mu, v0, t_end):
    """A non-rotating disc launched down an incline at its equilibrium overlap; returns the
    times and down-slope speeds."""
    th = math.radians(theta_deg)
    down = np.array([math.cos(th), -math.sin(th)])
    normal = np.array([math.sin(th), math.cos(th)])
    line = GroundProfile(np.array([[-50.0, 50 * math.tan(th)], [50.0, -50 * math.tan(th)]]))
    r, kn = 0.1, 1e8
    m = RHO * math.pi * r * r
    x0 = (r - m * G * math.cos(th) / kn) * normal
    st = discs([x0], r, RHO, v=[v0 * down], rotates=[False])
    system = DEMSystem(st, ContactParams(kn=kn, restitution=0.5, friction=mu), ground(line))
    dt = system.stable_dt()
    t, u = [], []
    while system.time < t_end:
        system.step(dt)
        t.append(system.time)
        u.append(float(st.v[0] @ down))
    return np.array(t), np.array(u)


@pytest.mark.parametrize(("theta", "mu"), [(20.0, 0.5), (25.0, 0.5), (28.0, 0.5), (35.0, 0.5)])
def test_block_on_incline_stops_iff_tan_below_mu_with_coulomb_deceleration(theta, mu):
    th = math.radians(theta)
    decel = G * (mu * math.cos(th) - math.sin(th))  # Coulomb sliding, rolling locked
    v0 = 2.0
    t_stop = v0 / decel if decel > 0 else np.inf
    t, u = _incline(theta, mu, v0, min(t_stop + 0.5, 1.5))
    sliding = (t > 0.05) & (u > 0.2 * v0) & (t < min(t_stop, 1.5) - 0.05)
    slope = np.polyfit(t[sliding], u[sliding], 1)[0]
    assert -slope == pytest.approx(decel, rel=0.02)
    stops = bool(np.all(np.abs(u[t > t_stop + 0.1]) < 1e-3)) if np.isfinite(t_stop) else False
    assert stops == (math.tan(th) < mu)
    if not stops:
        assert u[-1] > v0


def _collision(mu=0.2, mu_r=0.1, e=0.6):
    st = discs([[0.0, 0.0], [0.35, 0.08]], [0.1, 0.15], RHO, v=[[3.0, 0.5], [-1.0, 0.0]])
    st.w[:] = [40.0, 30.0]  # spinning: the contact slides
    p = ContactParams(kn=1e7, restitution=e, friction=mu, rolling=mu_r)
    return DEMSystem(st, p, gravity=(0.0, 0.0))


def _momenta(s):
    lin = s.mass @ s.v
    ang = np.sum(s.mass * (s.x[:, 0] * s.v[:, 1] - s.x[:, 1] * s.v[:, 0]) + s.inertia * s.w)
    return lin, ang


def test_collision_conserves_momentum_and_closes_the_energy_books():
    system = _collision()
    s = system.state
    p0, l0 = _momenta(s)
    e0 = system.energies()["total"]
    dt = system.stable_dt()
    worst, seen = 0.0, set()
    for _ in range(4000):
        system.step(dt)
        seen.add(system.pairs.size)
        p1, l1 = _momenta(s)
        assert np.allclose(p1, p0, rtol=0, atol=1e-12 * np.abs(p0).max())
        assert l1 == pytest.approx(l0, abs=1e-12 * abs(l0) + 1e-9)
        worst = max(worst, abs(system.energies()["total"] - e0) / e0)
    en = system.energies()
    assert seen == {0, 1} and system.pairs.size == 0  # it touched, then separated
    assert en["damping"] > 0.01 * e0 and en["friction"] > 0.01 * e0  # both channels used
    assert worst < 0.01


def test_settle_brings_a_bouncing_disc_to_rest():
    st = discs([[0.0, 1.0]], 0.1, RHO, v=[[1.0, 0.0]])
    p = ContactParams(kn=1e7, restitution=0.5, friction=0.5, rolling=0.1)
    system = DEMSystem(st, p, ground(GroundProfile.flat(0.0)))
    res = settle(system, v_rest=1e-3, t_max=10.0)
    assert res.settled and res.kinetic < 0.5 * st.mass[0] * 1e-6
    assert st.x[0, 1] == pytest.approx(0.1, abs=1e-3)  # resting on the floor


def test_bad_parameters_name_the_field():
    with pytest.raises(InputError, match="restitution"):
        ContactParams(kn=1e7, restitution=1.5)
    with pytest.raises(InputError, match="walls"):
        chain([[0.0, 0.0], [0.0, 0.0]])


def test_compiled_loop_matches_stepping_the_system():
    a, b = _collision(), _collision()
    for sysm in (a, b):
        sysm.walls = ground(GroundProfile(np.array([[-1.0, -0.2], [0.2, -0.2], [1.0, 0.3]])))
        sysm._wall_arrays = (sysm.walls.a, sysm.walls.b, sysm.walls.corner)
        sysm.gravity = np.array([0.0, -G])
    dt = a.stable_dt()
    for _ in range(3000):
        a.step(dt)
    b.advance(3000, dt)
    for k in ("x", "v", "w", "theta"):
        np.testing.assert_allclose(getattr(b.state, k), getattr(a.state, k), rtol=1e-9, atol=1e-12)
    for k, val in a.energies().items():
        assert b.energies()[k] == pytest.approx(val, rel=1e-9, abs=1e-9)
    assert a.wall_keys.size > 0  # it was on the ground


def test_disc_in_flight_with_drag_lands_where_the_ballistic_integrator_does():
    from rockblast.ballistics import fly

    p0, u0, k = np.array([0.0, 5.0]), np.array([20.0, 10.0]), 0.02
    st = discs([p0], 0.05, RHO, v=[u0], drag=[k])
    system = DEMSystem(st, ContactParams(kn=1e6), gravity=(0.0, -G))
    dt = 1e-4
    land = fly(p0[None], u0[None], k=np.array([k]), ground=GroundProfile.flat(0.0))
    system.advance(int(round(land.t[0] / dt)), dt)  # the centre reaches y = 0 there
    assert st.x[0, 0] == pytest.approx(land.x[0], rel=2e-3)
    assert st.x[0, 1] == pytest.approx(0.0, abs=2e-3 * land.x[0])
    e = system.energies()
    assert e["total"] == pytest.approx(0.5 * st.mass[0] * u0 @ u0 + st.mass[0] * G * 5.0, rel=1e-3)


def test_dem_is_a_simulation_system_and_resumes_bit_identically():
    from rockblast.simulation import Simulation
    from rockblast.simulation.system import System

    def make():
        st = discs([[0.0, 0.3], [0.25, 0.5]], [0.1, 0.12], RHO, v=[[1.0, 0.0], [-1.0, 0.0]])
        p = ContactParams(kn=1e7, restitution=0.5, friction=0.5, rolling=0.1)
        return DEMSystem(st, p, ground(GroundProfile.flat(0.0)))

    a = make()
    assert isinstance(a, System)
    sim = Simulation([a])
    dt = a.stable_dt()
    for _ in range(400):
        sim.step(dt)
    saved = a.get_state()
    for _ in range(400):
        sim.step(dt)
    b = make()
    b.set_state(saved)
    for _ in range(400):
        b.step(dt)
    assert np.array_equal(a.state.x, b.state.x) and np.array_equal(a.state.w, b.state.w)
    assert a.energies() == b.energies()
