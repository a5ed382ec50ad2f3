"""Borehole-pressure loading: the isentrope through the explosion state and the wall traction."""

import math

import numpy as np
import pytest

from rockblast.assembly.loads import borehole_load
from rockblast.materials.library import get_material
from rockblast.sph.borehole import BoreholeLoad, explosion_isentrope_C, isentrope_pressure


@pytest.fixture(scope="module")
def emulsion():
    return get_material("el_aljibe_emulsion")


def _jwl_pressure(A, B, R1, R2, w, V, E):
    """JWL p(V, E), E per unit initial volume, written out independently of the library."""
    return (
        A * (1 - w / (R1 * V)) * np.exp(-R1 * V)
        + B * (1 - w / (R2 * V)) * np.exp(-R2 * V)
        + w * E / V
    )


def test_isentrope_passes_through_the_explosion_state(emulsion):
    par = emulsion.flatten()[1]
    C = explosion_isentrope_C(par)
    A, B, R1, R2, w, E0 = 35.243e9, 4.163e9, 5.612, 1.185, 0.37, 2.757e9
    # p_s(1) equals the JWL pressure at V = 1 with the full energy E0 (about 2.0 GPa).
    assert isentrope_pressure(par, C, 1.0) == pytest.approx(
        _jwl_pressure(A, B, R1, R2, w, 1.0, E0), rel=1e-12
    )
    assert isentrope_pressure(par, C, 1.0) == pytest.approx(2.0e9, rel=0.02)


def test_isentrope_is_isentropic(emulsion):
    """Along p_s, dE = −p dV and p = p_JWL(V, E): integrate −p_s from V = 1 and compare."""
    par = emulsion.flatten()[1]
    C = explosion_isentrope_C(par)
    A, B, R1, R2, w, E0 = 35.243e9, 4.163e9, 5.612, 1.185, 0.37, 2.757e9
    V = np.linspace(1.0, 6.0, 20001)
    p = isentrope_pressure(par, C, V)
    E = E0 - np.concatenate([[0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(V))])
    assert np.allclose(_jwl_pressure(A, B, R1, R2, w, V, E), p, rtol=1e-6)


class _Wall:
    """Two faces of a 2D slot of width d and length L (one hole)."""

    def __init__(self, d=0.1, L=2.0):
        self.particle = np.array([0, 1])
        self.normal = np.array([[-1.0, 0.0], [1.0, 0.0]])
        self.area = np.array([L, L])
        self.t_light = np.array([0.0, 0.0])
        self.hole = np.array([0, 0])
        self.cavity_volume = np.array([d * L])
        self.charge_volume = np.array([d * L])


def test_pressure_follows_the_cavity_opening(emulsion):
    par, D = emulsion.flatten()[1], emulsion.burn.D
    wall = _Wall()
    x0 = np.array([[-0.05, 0.0], [0.05, 0.0]])
    load = BoreholeLoad(wall, [(par, D)], x0, spacing=0.01)
    assert np.all(load.pressure(-1e-6, x0) == 0.0)  # not lit yet
    t = 1.0  # long after the ramp
    # Each wall moves out by 0.05: the slot doubles its width, V = 2.
    x = x0 + np.array([[-0.05, 0.0], [0.05, 0.0]])
    C = explosion_isentrope_C(par)
    assert load.pressure(t, x) == pytest.approx(isentrope_pressure(par, C, 2.0), rel=1e-12)
    # Ramp: half way through 1.5 spacings of travel at D.
    half = 0.5 * 1.5 * 0.01 / D
    assert load.pressure(half, x0)[0] == pytest.approx(0.5 * isentrope_pressure(par, C, 1.0))


def test_decoupled_charge_starts_expanded(emulsion):
    """A charge filling half the cavity starts at V = 2."""
    par, D = emulsion.flatten()[1], emulsion.burn.D
    wall = _Wall()
    wall.charge_volume = wall.cavity_volume / 2
    x0 = np.array([[-0.05, 0.0], [0.05, 0.0]])
    load = BoreholeLoad(wall, [(par, D)], x0, spacing=0.01)
    C = explosion_isentrope_C(par)
    assert load.pressure(1.0, x0)[0] == pytest.approx(isentrope_pressure(par, C, 2.0))


def test_equivalent_energy_factor_scales_the_wall_pressure(emulsion):
    """A 2D row of holes S apart: the slot's pressure is diluted by πd/(4S)."""
    par, D = emulsion.flatten()[1], emulsion.burn.D
    x0 = np.array([[-0.05, 0.0], [0.05, 0.0]])
    full = BoreholeLoad(_Wall(), [(par, D)], x0, spacing=0.01)
    f = np.pi * 0.089 / (4 * 4.9)
    diluted = BoreholeLoad(_Wall(), [(par, D)], x0, spacing=0.01, factor=f)
    assert np.allclose(diluted.pressure(1.0, x0), f * full.pressure(1.0, x0), rtol=1e-14)


def _kalatongke_quick():
    from pathlib import Path

    from rockblast.assembly import build_case
    from rockblast.design import load_design

    path = Path(__file__).resolve().parents[1] / "examples" / "kalatongke_section.toml"
    design = load_design(path)
    return design, build_case(
        design, "quick", loading="borehole_pressure", charge_scaling=design.bench.charge_scaling
    )


def test_air_decks_belong_to_the_cavity_and_every_wall_face_is_lit():
    """Kalatongke: decoupled 32 mm cartridges in 42 mm holes with an air deck between the
    stemming and the charge. The cavity of each 2D slot is the hole width times the charge
    plus air-deck length; the charge volume is the cartridge's; every wall face is lit, no
    earlier than its hole fires and no later than the detonation needs to run the column;
    no air particle is a wall particle (the deck's gas is the products')."""
    from rockblast.assembly.particles import AIR

    design, case = _kalatongke_quick()
    wall = case.wall
    for k, h in enumerate(design.holes):
        charge = h.charge.length
        deck = sum(a.bottom_depth - a.top for a in h.air_decks)
        assert wall.cavity_volume[k] == pytest.approx(h.diameter * (charge + deck), rel=1e-9)
        assert wall.charge_volume[k] == pytest.approx(h.charge.diameter * charge, rel=1e-9)
        lit = wall.t_light[wall.hole == k]
        D = get_material("kalatongke_explosive").burn.D
        assert np.all(np.isfinite(lit))
        assert lit.min() >= h.delay - 1e-12 and lit.max() <= h.delay + charge / D + 1e-9
    assert not np.any(case.role[wall.particle] == AIR)


def test_equivalent_energy_uses_the_cartridge_diameter():
    """f = π d_c/(4S) with d_c the decoupled cartridge's diameter (32 mm), not the hole's:
    the real charge per unit thickness ρπd_c²/(4S) over the slot's ρ d_c."""
    design, case = _kalatongke_quick()
    load = borehole_load(case)
    expected = np.pi * 0.032 / (4 * design.bench.spacing)
    assert np.allclose(load.factor, expected, rtol=1e-12)


def test_prescribed_history_needs_no_explosive():
    """With a history and no explosives each face takes p(t) as a step at its lighting time
    (no burn ramp); with neither, the load is refused."""
    wall = _Wall()
    wall.t_light = np.array([0.0, 1e-4])
    x0 = np.array([[-0.05, 0.0], [0.05, 0.0]])
    load = BoreholeLoad(wall, None, x0, spacing=0.01, history=lambda t: 3e6 + 0.0 * t)
    assert np.array_equal(load.pressure(5e-5, x0), [3e6, 0.0])
    assert np.array_equal(load.pressure(1e-4, x0), [3e6, 3e6])
    with pytest.raises(ValueError, match="history"):
        BoreholeLoad(wall, None, x0, spacing=0.01)


# ------------------------------------------------------------------ venting at the collar
from rockblast.sph.borehole import choked_mass_flux, isentrope_exponent  # noqa: E402


class _VentWall(_Wall):
    """The slot of _Wall plus its stemming base: face 2 at depth ``plug``, normal towards
    the collar (+y); the side faces lie deeper."""

    def __init__(self, d=0.1, L=2.0, plug=1.0):
        super().__init__(d, L)
        self.particle = np.array([0, 1, 2])
        self.normal = np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
        self.area = np.array([L, L, d])
        self.t_light = np.zeros(3)
        self.hole = np.zeros(3, dtype=np.int64)
        self.depth = np.array([plug + 0.5 * L, plug + 0.5 * L, plug])


def _gas_jwl(omega=0.4, rho0=1000.0, e0=4e9):
    """A JWL row with A = B = 0: the isentrope is the ideal-gas C V^−(1+ω)."""
    return np.array([rho0, 0.0, 0.0, 4.0, 1.0, omega, e0])


def test_isentrope_exponent_is_the_log_slope(emulsion):
    par = emulsion.flatten()[1]
    C = explosion_isentrope_C(par)
    V = np.array([0.8, 1.0, 2.0, 5.0, 20.0])
    h = 1e-6
    slope = -(
        np.log(isentrope_pressure(par, C, V * (1 + h)))
        - np.log(isentrope_pressure(par, C, V * (1 - h)))
    ) / (np.log1p(h) - np.log1p(-h))
    assert np.allclose(isentrope_exponent(par, C, V), slope, rtol=1e-6)
    assert isentrope_exponent(par, C, 200.0) == pytest.approx(1.37, rel=1e-3)  # → 1 + ω


def test_choked_flux_by_hand():
    # γ = 1.4: Γ = (2/2.4)^3 = 0.5787; γ = 5/3: Γ = (3/4)^2 = 0.5625; ṁ/A = Γρc
    for g, big in ((1.4, (2 / 2.4) ** 3), (5 / 3, 0.5625)):
        c = math.sqrt(g * 1e5 / 1.2)
        assert choked_mass_flux(1e5, 1.2, g) == pytest.approx(big * 1.2 * c, rel=1e-12)


def test_rigid_hole_blows_down_as_the_isentropic_vessel():
    """Rigid walls, plug depth 0 (open from the start): p(t)/p0 = (1 + (γ−1)/2 · Γ c0 w t
    / V)^(−2γ/(γ−1)) for a gas p ∝ ρ^γ leaving a vessel of volume V through a choked
    orifice of area w (integrate dm/dt = −Γ c w m/V with c ∝ m^((γ−1)/2))."""
    d, L, w = 0.1, 2.0, 0.1
    wall = _VentWall(d, L, plug=0.0)
    par = _gas_jwl()
    x0 = np.array([[-0.05, 0.0], [0.05, 0.0], [0.0, 1.0]])
    load = BoreholeLoad(
        wall, [(par, math.inf)], x0, spacing=0.01, vent_area=w, plug_density=1.0
    )  # no ramp; the plug of length 0 is out at once
    g = 1.0 + par[5]
    C = explosion_isentrope_C(par)
    p0 = isentrope_pressure(par, C, 1.0)
    c0 = math.sqrt(g * p0 / par[0])
    big = (2 / 2.4) ** 3  # Γ(1.4), written out
    assert g == pytest.approx(1.4)
    tau = d * L / (big * c0 * w)
    times = np.linspace(0.0, 3 * tau, 6001)
    got = []
    for t in times:
        load.vent(t, x0)
        got.append(load.pressure(t, x0)[0])
    exact = p0 * (1 + 0.5 * (g - 1) * times / tau) ** (-2 * g / (g - 1))
    assert load.vented[0]
    assert np.allclose(got, exact, rtol=5e-4)  # measured 1e-4: the step's c is held
    assert got[-1] < 0.05 * p0


def test_hole_vents_when_the_stemming_plug_is_out_and_stays_open():
    """Rigid walls keep V = 1 and p = p0 until the collar opens: a frictionless plug of
    length L and density ρ_s leaves at t_v = L √(2ρ_s/p0) (s = p0 t²/(2ρ_s L))."""
    L, rho_s = 1.0, 2000.0
    wall = _VentWall(plug=L)
    par = _gas_jwl()
    x0 = np.array([[-0.05, 0.0], [0.05, 0.0], [0.0, 1.0]])
    load = BoreholeLoad(
        wall, [(par, math.inf)], x0, spacing=0.01, vent_area=0.1, plug_density=rho_s
    )
    p0 = isentrope_pressure(par, explosion_isentrope_C(par), 1.0)
    t_v = L * math.sqrt(2 * rho_s / p0)
    dt = t_v / 2000
    t = 0.0
    while not load.vented[0]:
        load.vent(t, x0)
        t += dt
    assert t - dt == pytest.approx(t_v, abs=2 * dt)
    assert load.lost[0] == pytest.approx(0.0, abs=1e-3)  # it has only just opened
    for _ in range(200):
        load.vent(t, x0)
        t += dt
    assert load.vented[0] and load.lost[0] > 0.0
    assert load.pressure(t, x0)[0] < p0
    # the state round-trips (checkpoints); a load without vent_area never vents
    twin = BoreholeLoad(
        wall, [(par, math.inf)], x0, spacing=0.01, vent_area=0.1, plug_density=rho_s
    )
    twin.set_state(load.get_state())
    assert twin.lost[0] == load.lost[0] and twin.vented[0] and twin._t_last == load._t_last
    assert np.array_equal(twin.plug, load.plug)
    closed = BoreholeLoad(wall, [(par, math.inf)], x0, spacing=0.01)
    for k in range(100):
        closed.vent(k * t_v, x0)
    assert not closed.vented[0] and closed.lost[0] == 0.0
    with pytest.raises(ValueError, match="plug_density"):
        BoreholeLoad(wall, [(par, math.inf)], x0, spacing=0.01, vent_area=0.1)


def test_design_venting_sets_the_collar_and_the_plug():
    """bench.venting = "collar": vent area = the hole's width (2D slot), plug density = the
    stemming's, plug length = the stemming's (the shallowest wall face: the Kalatongke
    holes have 0.6 m of stemming over an air deck); "none" (the default) never vents; an
    unknown value is refused naming the field."""
    design, case = _kalatongke_quick()
    assert design.bench.venting == "none"
    assert borehole_load(case).vent_area is None
    vented = design.model_copy(
        update={"bench": design.bench.model_copy(update={"venting": "collar"})}
    )
    from rockblast.assembly import build_case

    case = build_case(
        vented, "quick", loading="borehole_pressure", charge_scaling=design.bench.charge_scaling
    )
    load = borehole_load(case)
    rho_s = get_material("el_aljibe_stemming").density
    for k, h in enumerate(design.holes):
        assert load.vent_area[k] == pytest.approx(h.diameter)
        assert load.plug_density[k] == pytest.approx(rho_s)
        assert load._plug_length[k] == pytest.approx(0.6, abs=1e-9)
    bad = design.to_dict()
    bad["bench"]["venting"] = "sideways"
    from rockblast.design.load import design_from_dict

    with pytest.raises(ValueError, match="venting"):  # InputError(s) are ValueErrors
        design_from_dict(bad)


def test_solver_checkpoints_carry_the_venting_state():
    """The solver's get_state/set_state round-trip a load's state (load<k>_<name> keys)."""
    from rockblast.verification.pulse_cavity import pulse_cavity

    case = pulse_cavity(a=0.1, dx=0.05, extent=1.0, period=1e-3)
    s = case.solver()
    load = s.loads[0]
    load.lost[:] = 0.37
    load.vented[:] = True
    load.plug[:] = [[0.5, 12.0]]
    state = s.get_state()
    assert state["load0_lost"][0] == 0.37
    fresh = pulse_cavity(a=0.1, dx=0.05, extent=1.0, period=1e-3).solver()
    fresh.set_state(state)
    assert fresh.loads[0].lost[0] == 0.37 and fresh.loads[0].vented[0]
    assert np.array_equal(fresh.loads[0].plug, load.plug)


def test_products_lit_after_the_hole_vented_come_in_whole():
    """A column still burning when the hole opens: the vented products are counted
    against the whole charge, so the share left jumps up when the rest of the column is
    lit (its products have lost nothing), and no mass appears or vanishes."""
    wall = _VentWall(plug=0.0)
    wall.t_light = np.array([0.0, 1e-3, 0.0])  # the second side lights 1 ms later
    par = _gas_jwl()
    x0 = np.array([[-0.05, 0.0], [0.05, 0.0], [0.0, 1.0]])
    load = BoreholeLoad(wall, [(par, math.inf)], x0, spacing=0.01, vent_area=0.1, plug_density=1.0)
    for t in np.arange(0.0, 1e-3, 1e-6):
        load.vent(t, x0)
    frac_early = (wall.area[0] + wall.area[2]) / wall.area.sum()
    lost = load.lost[0]
    assert 0.0 < lost < frac_early
    assert load.remaining([frac_early])[0] == pytest.approx((frac_early - lost) / frac_early)
    load.vent(1e-3, x0)  # the rest lights: lost grows by one step's outflow only
    assert load.lost[0] - lost < 0.01 * lost
    assert load.remaining([1.0])[0] == pytest.approx(1.0 - load.lost[0])


def test_venting_run_resumes_bit_for_bit_through_an_hdf5_checkpoint(tmp_path):
    """A venting load inside the solver: checkpoint through write/read_checkpoint (HDF5),
    run on, restore into a fresh solver and run the same steps: identical states."""
    from resume_check import assert_same_state, cavity_with_load, checkpoint_and_resume

    par = np.array([1000.0, 0.0, 0.0, 4.0, 1.0, 0.4, 2.5e8])

    def load(s, wall, dx):
        return BoreholeLoad(
            wall, [(par, 5000.0)], s.state.x[wall.particle], dx, vent_area=0.02, plug_density=2000.0
        )

    s, r = checkpoint_and_resume(lambda: cavity_with_load(load), tmp_path / "c.h5")
    assert s.loads[0].vented[0] and 0.0 < s.loads[0].lost[0] < 1.0
    assert_same_state(s, r)


# ------------------------------------------------------------ the gas-column option
def test_borehole_gas_option_picks_the_load_and_uniform_stays_the_default():
    """bench.borehole_gas: "uniform" (the default) builds the uniform BoreholeLoad with the
    same pressures as before; "column" the GasColumnLoad with one cell per wall spacing
    along the charge, the stemming's plug (length, density, the slot's width as section,
    2 per unit thickness of wall perimeter) and the dilution factor πd_c/(4S); an unknown
    value is refused naming the field."""
    from rockblast.assembly import build_case
    from rockblast.design.load import design_from_dict
    from rockblast.sph.column_load import GasColumnLoad

    design, case = _kalatongke_quick()
    assert design.bench.borehole_gas == "uniform"
    uniform = borehole_load(case)
    assert type(uniform) is BoreholeLoad
    col = design.model_copy(
        update={"bench": design.bench.model_copy(update={"borehole_gas": "column"})}
    )
    case_c = build_case(
        col, "quick", loading="borehole_pressure", charge_scaling=design.bench.charge_scaling
    )
    load = borehole_load(case_c)
    assert isinstance(load, GasColumnLoad)
    assert np.allclose(load.factor, np.pi * 0.032 / (4 * design.bench.spacing), rtol=1e-12)
    rho_s = get_material("el_aljibe_stemming").density
    for k, h in enumerate(design.holes):
        assert load.vent_area[k] == pytest.approx(h.diameter)
        assert load.plug_density[k] == pytest.approx(rho_s)
        assert load._plug_length[k] == pytest.approx(0.6, abs=1e-9)
        n = load.offset[k + 1] - load.offset[k]
        extent = np.ptp(case_c.wall.depth[case_c.wall.hole == k])
        assert n == round(extent / np.median(case_c.state.dx0[case_c.wall.particle]))
    assert np.allclose(load.perimeter, 2.0)
    assert len(load.damage_vent["free"]) > 0
    bad = design.to_dict()
    bad["bench"]["borehole_gas"] = "tube"
    with pytest.raises(ValueError, match="borehole_gas"):
        design_from_dict(bad)


def test_free_surface_is_floor_face_and_bench_top_or_roof():
    """The free surface of a bench (El Aljibe): the floor in front, the face, the bench top
    back to the model's end; of a heading (Kalatongke): floor, face, the opening's roof."""
    from pathlib import Path

    from rockblast.assembly.loads import free_surface
    from rockblast.design import load_design

    kal, _ = _kalatongke_quick()
    alj = load_design(Path(__file__).resolve().parents[1] / "examples" / "el_aljibe.toml")
    for design, end in ((kal, "x_front"), (alj, "x_back")):
        b = design.bench
        line = free_surface(b)
        assert np.allclose(line[0], [b.x_front, 0.0]) and np.allclose(line[1:-1], b.face)
        assert np.allclose(line[-1], [getattr(b, end), b.height])
    assert kal.bench.kind == "heading" and alj.bench.kind == "bench"
