"""A heap of discs poured on a floor: its angle of repose against the friction it has.

No closed form gives the repose angle of a disc heap; the measured dependence (Zhou, Xu,
Yu & Zulli 2001, "Numerical investigation of the angle of repose of monosized spheres",
Phys. Rev. E 64:021301: rolling and sliding friction are what let a heap stand, and the
angle grows with either) is what these tests hold the DEM to: round discs free to roll
spread into a nearly flat pile whatever their sliding friction, rolling resistance raises
the heap, and discs that cannot roll stand steepest. docs/dem.md gives the measured angles
(and why no value within 3° of a reference is claimed).
"""

import math

import numpy as np
import pytest

from rockblast.dem import ContactParams, DEMSystem, chain, discs, settle


def poured_heap(mu, mu_r, rotates, n, seed=0, rate=80.0):
    """Discs (r 35–65 mm) poured from 1.6 m through four slots 0.1 m apart onto a floor
    with the same friction; returns the rest state."""
    rng = np.random.default_rng(seed)
    r = rng.uniform(0.035, 0.065, n)
    slot = np.array([-0.15, -0.05, 0.05, 0.15])[np.arange(n) % 4]
    x = np.column_stack([slot + rng.uniform(-0.01, 0.01, n), np.full(n, 1.6)])
    v = np.column_stack([np.zeros(n), np.full(n, -3.0)])
    st = discs(x, r, 2700.0, v=v, rotates=np.full(n, rotates), t_start=np.arange(n) / rate)
    p = ContactParams(kn=2e6, restitution=0.3, friction=mu, rolling=mu_r)
    system = DEMSystem(st, p, chain([[-5.0, 0.0], [5.0, 0.0]]))
    settle(system, v_rest=5e-3, t_max=n / rate + 3.0)
    return st


def repose_angle(st, bin_width=0.1, band=(0.15, 0.85)):
    """Mean of the two flanks' angles: a line through the top of each bin of the surface
    between 15 % and 85 % of the heap height."""
    x, top = st.x[:, 0], st.x[:, 1] + st.r
    angles = []
    for side in (-1.0, 1.0):
        d = side * x
        sel = d > 0
        k = np.floor(d[sel] / bin_width).astype(int)
        centres = np.array([(j + 0.5) * bin_width for j in np.unique(k)])
        heights = np.array([top[sel][k == j].max() for j in np.unique(k)])
        ok = (heights > band[0] * heights.max()) & (heights < band[1] * heights.max())
        if ok.sum() < 2:
            angles.append(0.0)
            continue
        angles.append(-math.degrees(math.atan(np.polyfit(centres[ok], heights[ok], 1)[0])))
    return float(np.mean(angles))


def test_heap_stands_only_with_rolling_resistance():
    rolling_free = repose_angle(poured_heap(0.5, 0.0, True, 120))
    locked = repose_angle(poured_heap(0.5, 0.0, False, 120))
    assert rolling_free < 8.0  # round discs roll off: a nearly flat pile
    assert locked > 15.0 and locked > rolling_free + 10.0


@pytest.mark.validation
def test_repose_angle_grows_with_rolling_and_sliding_friction():
    n = 300
    free = repose_angle(poured_heap(0.5, 0.0, True, n))
    rolling = repose_angle(poured_heap(0.5, 0.3, True, n))
    locked = repose_angle(poured_heap(0.5, 0.0, False, n))
    slippery = repose_angle(poured_heap(0.1, 0.0, False, n))
    assert free < rolling < locked
    assert slippery < locked - 15.0
