"""A bonded DEM stepped in a fresh process, as a Dask sweep worker steps it: the compiled
loop calls a parallel kernel, which crashed the process (a segfault, exit −11) when
Numba's thread pool had not been started first (rockblast.dem.bond_loop starts it)."""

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


def test_a_bonded_dem_steps_in_a_fresh_process():
    res = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                         timeout=300)  # fmt: skip
    assert res.returncode == 0, res.stderr[-2000:]
    assert int(res.stdout.strip().splitlines()[-1]) > 20  # the packed discs
