"""The FEM far field built from a design (assembly/far_field.py): what the particles gave
up the elements hold, the tie's ghost band, the dashpots, and the refusals."""

import numpy as np
import pytest

from rockblast.assembly import build_case
from rockblast.design import load_design
from rockblast.design.load import design_from_dict
from rockblast.errors import InputError, InputErrors
from rockblast.sph.state import GHOST, VISCOUS

EXAMPLE = "examples/el_aljibe.toml"


def _design(**far):
    d = load_design(EXAMPLE)
    data = d.to_dict()
    data["far_field"] = {"method": "fem", **far}
    return design_from_dict(data, base_dir="examples")


@pytest.fixture(scope="module")
def cases():
    sph = build_case(load_design(EXAMPLE), "quick", loading="borehole_pressure")
    fem = build_case(
        _design(back="15 m", bottom="7 m", growth=1.1), "quick", loading="borehole_pressure"
    )
    return sph, fem


def test_elements_hold_exactly_the_mass_the_particles_gave_up(cases):
    """Free particles + elements = the all-SPH case's mass (the lattice tiles the far-field
    layer and the interfaces lie on its cell faces), to 1e-5: the lattice's cells, adjusted
    to its cuts, are not exactly square, and the mesh's outer lines are placed from the
    cell size √(m/ρ) (measured 5e-7)."""
    sph, fem = cases
    st = fem.state
    free = (st.flags & GHOST) == 0
    m = fem.far_field
    sys = m.system()
    rho = m.material.density
    assert st.mass[free].sum() + rho * sys.vol0.sum() == pytest.approx(
        sph.state.mass.sum(), rel=1e-5
    )
    assert sys.mass.sum() == pytest.approx(rho * sys.vol0.sum(), rel=1e-12)


def test_ghost_band_lies_in_the_mesh_and_is_deep_enough(cases):
    _, fem = cases
    st, m = fem.state, fem.far_field
    ghost = (st.flags & GHOST) != 0
    assert ghost.any() and not np.any(st.flags[ghost] & VISCOUS)
    elem, _ = m.system().locate(st.x[ghost])
    assert np.all(elem >= 0)
    # depth into the far field of the deepest ghost: at least one kernel support 2h
    depth = np.hypot(np.maximum(m.x_b - st.x[ghost, 0], 0), np.maximum(m.y_b - st.x[ghost, 1], 0))
    assert depth.max() >= 2.0 * st.h.max()
    # no free particle inside the far field
    free = ~ghost
    assert np.all((st.x[free, 0] > m.x_b) & (st.x[free, 1] > m.y_b))


def test_dashpots_on_the_outer_faces_only(cases):
    _, fem = cases
    m = fem.far_field
    x = m.mesh.x[m.dashpot_faces]
    lo = m.mesh.x.min(axis=0)
    on_back = np.all(np.isclose(x[..., 0], lo[0]), axis=1)
    on_bottom = np.all(np.isclose(x[..., 1], lo[1]), axis=1)
    assert np.all(on_back | on_bottom) and on_back.any() and on_bottom.any()


def test_graded_elements_grow_outwards(cases):
    _, fem = cases
    xs = np.unique(np.round(fem.far_field.mesh.x[:, 0], 9))
    widths = np.diff(xs[xs <= fem.far_field.x_b + 1e-9])[::-1]  # from the interface out
    assert widths[0] == pytest.approx(fem.spacings[0] if fem.spacings else 0.2, rel=0.2)
    assert np.all(widths[1:] >= widths[:-1] * (1 - 1e-9))


@pytest.mark.parametrize(
    "far, match",
    [
        ({"back": "25 m", "bottom": "7 m"}, "thickness"),  # reaches the hole
        ({"back": "15 m", "bottom": "13 m"}, "thickness"),  # reaches the face clusters
        ({"back": "0.2 m", "bottom": "7 m"}, "ghost band"),
    ],
)
def test_layers_that_cannot_be_far_field_are_refused(far, match):
    with pytest.raises(InputError, match=match):
        build_case(_design(**far), "quick", loading="borehole_pressure")


def test_fem_far_field_needs_a_thickness():
    with pytest.raises(InputErrors, match=r"far_field\.thickness: an FEM far field needs"):
        _design()


def test_ids_stay_rows_and_name_the_same_particles(cases):
    """After the far field took its particles, ids are 0 … n − 1 again and every monitor,
    the borehole wall and the per-particle tables name the particles they named before."""
    sph, fem = cases
    st = fem.state
    assert np.array_equal(st.id, np.arange(st.n))
    for name, ms in fem.monitors.items():
        before = sph.state.x[sph.monitors[name].ids]
        assert np.array_equal(st.x[ms.ids], before), name
    assert np.array_equal(st.x[fem.wall.particle], sph.state.x[sph.wall.particle])
    assert np.array_equal(fem.wall.normal, sph.wall.normal)
    assert fem.role.size == fem.hole.size == fem.depth.size == fem.band.size == st.n
    # the same material sits where it sat
    pos = {
        tuple(p): r for p, r in zip(sph.state.x.round(9).tolist(), sph.role.tolist(), strict=True)
    }
    assert all(
        pos[tuple(p)] == r for p, r in zip(st.x.round(9).tolist(), fem.role.tolist(), strict=True)
    )


# --- the far field as a joint: penalty contact instead of the tie ----------------------


@pytest.fixture(scope="module")
def contact_case():
    return build_case(
        _design(back="15 m", bottom="7 m", growth=1.1, coupling="contact", friction=0.5),
        "quick",
        loading="borehole_pressure",
    )


def test_a_contact_far_field_keeps_no_ghosts_and_no_mass_is_lost(cases, contact_case):
    sph, _ = cases
    st, m = contact_case.state, contact_case.far_field
    assert not np.any(st.flags & GHOST)
    assert st.mass.sum() + m.material.density * m.system().vol0.sum() == pytest.approx(
        sph.state.mass.sum(), rel=1e-5
    )


def test_the_contact_surface_is_the_whole_interface_and_the_rock_touches_it(contact_case):
    """The contact faces lie on x = x_b or y = y_b and their lengths add up to the
    interface's (the back interface from y_b to the layer's top, the bottom one from x_b
    to its end); every particle next to the interface faces it at a gap of less than 1e-3
    of its cell (its cell face is the interface) and starts unloaded; the built coupling
    is the contact with the design's friction."""
    from rockblast.simulation.contact import PenaltyContact

    m = contact_case.far_field
    x = m.mesh.x[m.contact["faces"]]
    on_back = np.all(np.isclose(x[..., 0], m.x_b), axis=1)
    on_bottom = np.all(np.isclose(x[..., 1], m.y_b), axis=1)
    assert np.all(on_back | on_bottom)
    length = np.linalg.norm(x[:, 1] - x[:, 0], axis=1)
    top, right = m.mesh.x[:, 1].max(), m.mesh.x[:, 0].max()
    assert length[on_back].sum() == pytest.approx(top - m.y_b, rel=1e-9)
    assert length[on_bottom].sum() == pytest.approx(right - m.x_b, rel=1e-9)
    sim = contact_case.simulation()
    pc = sim.couplings[0]
    assert isinstance(pc, PenaltyContact) and pc.mu == 0.5
    raw, face, *_, dx, rows = pc.gaps()
    sx = sim.system("sph").state.x[rows]
    near = np.minimum(np.abs(sx[:, 0] - m.x_b), np.abs(sx[:, 1] - m.y_b)) < 0.5 * dx + 1e-9
    assert near.sum() > 100 and np.all(face[near] >= 0)
    # the lattice's cells are not exactly square: raw overlaps up to 3e-4 r (measured), the
    # contact starts from them (no initial force) and every candidate starts unloaded
    assert np.all(np.abs(raw[near]) < 1e-3 * dx[near])
    assert np.all(raw - pc.g0 >= 0.0)


def test_contact_needs_an_fem_far_field():
    with pytest.raises(InputErrors, match=r"far_field\.coupling"):
        _design(method="sph", coupling="contact")


def test_a_contact_surface_no_particle_touches_is_a_named_error(contact_case):
    """Candidates taken from 5 m inside the near field never meet the interface faces."""
    from dataclasses import replace

    st, m = contact_case.state, contact_case.far_field
    far_ids = st.id[(st.x[:, 0] > m.x_b + 5.0) & (st.x[:, 1] > m.y_b + 5.0)]
    assert far_ids.size > 0
    bad = replace(m, contact={**m.contact, "ids": far_ids})
    sph, fem = contact_case.solver(), bad.system()
    with pytest.raises(InputError, match="no particle lies on") as err:
        bad.coupling(sph, fem)
    assert err.value.field == "far_field.coupling"
