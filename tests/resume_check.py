"""Shared scaffolding of the bit-for-bit resume tests of borehole loads (imported by
test_borehole_load.py and test_gas_column.py)."""

from __future__ import annotations

import numpy as np

from rockblast.run.checkpoint import read_checkpoint, write_checkpoint
from rockblast.verification.pulse_cavity import circular_cavity_wall, pulse_cavity
from rockblast.verification.setups import lattice


def cavity_with_load(make_load, a=0.1, dx=0.025, extent=0.6):
    """The pulse-loaded cavity's solver with its load replaced by ``make_load(solver, wall,
    dx)`` (the cavity wall of a quarter plane, hole radius ``a``)."""
    s = pulse_cavity(a=a, dx=dx, extent=extent, period=1e-3).solver()
    x = lattice([0.0, 0.0], [extent, extent], dx)
    wall = circular_cavity_wall(x, dx, np.hypot(x[:, 0], x[:, 1]) < a)
    s.loads[0] = make_load(s, wall, dx)
    return s


def checkpoint_and_resume(make, path, before=30, after=40):
    """Step ``make()`` ``before`` steps, checkpoint it through HDF5 at ``path``, step on
    ``after``; restore a fresh ``make()`` from the checkpoint and step it ``after`` too.
    Returns (the run, the resumed run)."""
    s = make()
    for _ in range(before):
        s.step(s.stable_dt())
    write_checkpoint(path, s.get_state(), {"x": 1}, s.time, s.step_count)
    for _ in range(after):
        s.step(s.stable_dt())
    r = make()
    r.set_state(read_checkpoint(path)[0])
    for _ in range(after):
        r.step(r.stable_dt())
    return s, r


def assert_same_state(s, r) -> None:
    """Every state array and the time identical (NaN equal to NaN)."""
    A, B = s.get_state(), r.get_state()
    for k, v in A.items():
        if isinstance(v, np.ndarray):
            assert np.array_equal(v, B[k], equal_nan=True), k
    assert A["time"] == B["time"]
