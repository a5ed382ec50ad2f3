"""One case type: a blast built from a design and a verification set-up are both a
``rockblast.simulation.case.Case``, and every solver made from a case gets loads of its
own (a borehole load keeps state as its charge burns and vents: ``lost``, the plug)."""

import pytest

from rockblast.assembly import build_case
from rockblast.design import load_design
from rockblast.simulation.case import Case
from rockblast.verification.pulse_cavity import pulse_cavity
from rockblast.verification.setups import elastic_strip


@pytest.fixture(scope="module")
def blast():
    return build_case(load_design("examples/minimal.toml"), "quick", loading="borehole_pressure")


def test_blast_and_verification_cases_are_one_type(blast):
    assert isinstance(blast, Case) and isinstance(elastic_strip(), Case)
    assert isinstance(pulse_cavity(), Case)
    assert len(blast.loads) == 1  # the borehole pressure the case carries


def test_two_solvers_of_one_case_do_not_share_a_load(blast):
    a, b = blast.solver(), blast.solver()
    la, lb = a.loads[0], b.loads[0]
    assert la is not lb and la is not blast.loads[0]
    la.lost[:] = 0.5  # what venting does to a load's state
    assert not lb.lost.any() and not blast.loads[0].lost.any()
