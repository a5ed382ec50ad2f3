"""The minimal example (examples/minimal.toml): one hole, one material each, run at its
quick resolution end to end, and its face velocities inside an independent bound.

Energy bound: the burden in front of one hole (mass M = ρ_rock·B·S·H, B the mean burden,
S the spacing, H the bench height) cannot move faster on average than if all the chemical
energy e·C of the hole's charge C went into its kinetic energy, ½Mv² ≤ e·C, so
v ≤ √(2eC/M); e = E0/ρ0 of the explosive's JWL (Lee, Hornig & Kury 1968, UCRL-50422), the
detonation energy per unit mass. Only a fraction of it becomes kinetic energy (the rest
crushes, cracks and heats the rock and leaves with the gases), so a face faster than the
bound means too much charge in the 2D section (the "slot" scaling of a row, about 40 times
the row's charge here, would throw it at several times the bound). Below: a face that does not move
(under 1 m/s at every height) means no blast.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from rockblast.blast import run_blast
from rockblast.design import load_design
from rockblast.design.derived import mean_burden
from rockblast.materials.library import get_material

MINIMAL = Path(__file__).resolve().parents[1] / "examples" / "minimal.toml"


@pytest.fixture(scope="module")
def minimal(tmp_path_factory):
    out = tmp_path_factory.mktemp("minimal")
    return run_blast(load_design(MINIMAL), preset="quick", output=out), out


def test_minimal_is_minimal():
    d = load_design(MINIMAL)
    assert len(d.holes) == 1 and not d.holes[0].charge.decks and not d.holes[0].air_decks
    assert not (d.rock.layers or d.rock.inclusions or d.rock.joints)
    assert d.bench.charge_scaling == "equivalent_energy"  # a row, not a trench


def test_minimal_face_velocity_within_energy_bound(minimal):
    summary, _ = minimal
    d = load_design(MINIMAL)
    h = d.holes[0]
    explosive = get_material(h.charge.explosive)
    rock = get_material(d.rock.material)
    e = explosive.eos.E0 / explosive.density  # J/kg
    charge = explosive.density * math.pi * h.diameter**2 / 4 * h.charge.length
    burden_mass = rock.density * mean_burden(d, 0) * d.bench.spacing * d.bench.height
    v_max = math.sqrt(2 * e * charge / burden_mass)
    assert 30.0 < v_max < 40.0  # 81 kg of ANFO against 3 m x 3.5 m x 12 m of limestone
    v = [r["velocity_m_s"] for r in summary["face"]]
    assert len(v) == 3
    assert max(v) > 1.0, v
    assert all(0.0 < x < v_max for x in v), (v, v_max)


def test_minimal_quick_run_is_small(minimal):
    """The cost of the quick run is its particles times its steps (the wall time depends on
    the machine: about 30 s on one core of a shared 2-core machine, with a warm JIT cache)."""
    summary, _ = minimal
    assert summary["preset"] == "quick"
    assert summary["particles"] < 5_000 and summary["steps"] < 3_000, summary
