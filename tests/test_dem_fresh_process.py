"""A bonded DEM stepped in a fresh process, as a Dask sweep worker steps it: the compiled
loop calls a parallel kernel, which crashed the process (a segfault, exit −11) when
Numba's thread pool had not been started first (rockblast.dem.bond_loop and .kernels
start it). The plain DEM's compiled loop (rockblast.dem.loop) calls one too: the contact
forces (kernels.pair_forces) and the search."""

import subprocess
import sys

SCRIPT = """
from rockblast.dem.bonded import BondParams
from rockblast.dem.specimen import pack
p = BondParams(effective_modulus=51e9, stiffness_ratio=1.0, friction=1.0, bond_modulus=42e9,
               bond_stiffness_ratio=1.0, tensile_strength=30e6, cohesion=350e6,
               friction_angle=65.0)
sp = pack(0.016, 0.016, 1.0e-3, 1.66e-3, 0.16, 2600.0, p, seed=3)
print(sp.state.n)
"""

PLAIN = """
import numpy as np
from rockblast.dem.loop import advance  # the loop's module first, nothing else imported
from rockblast.dem import ContactParams, DEMSystem, chain, discs
x = np.stack(np.meshgrid(np.arange(10), np.arange(10)), -1).reshape(-1, 2) * 0.02 + 0.05
s = DEMSystem(discs(x, 0.0102, 2600.0), ContactParams(kn=1e6),
              walls=chain([[0.0, 0.0], [1.0, 0.0]]))
s.advance(50, s.stable_dt())
print(s.pairs.size)
"""


def test_a_bonded_dem_steps_in_a_fresh_process():
    res = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                         timeout=300)  # fmt: skip
    assert res.returncode == 0, res.stderr[-2000:]
    assert int(res.stdout.strip().splitlines()[-1]) > 20  # the packed discs


def test_a_plain_dem_steps_in_a_fresh_process():
    res = subprocess.run([sys.executable, "-c", PLAIN], capture_output=True, text=True,
                         timeout=300)  # fmt: skip
    assert res.returncode == 0, res.stderr[-2000:]
    assert int(res.stdout.strip().splitlines()[-1]) > 50  # of the grid's 180 neighbours
