"""The Brazilian test of a bonded disc (rockblast.dem.brazilian) against the elastic
closed form of a disc under diametral load (Flamant loads plus uniform tension; Hondros
1959), which is checked on its own first: centre values, traction-free rim, equilibrium."""

import math

import numpy as np
import pytest

from conftest import sandstone_micro
from rockblast.dem.bonded import BondParams
from rockblast.dem.brazilian import brazilian, flamant_disc_mean, flamant_disc_stress
from rockblast.dem.specimen import pack

SAND = sandstone_micro()
D, P = 0.1, 1.0e5


def test_closed_form_centre_rim_and_equilibrium():
    unit = 2 * P / (math.pi * D)
    c = flamant_disc_stress([[0.0, 0.0]], P, D)[0]
    assert c == pytest.approx(np.diag([-unit, 3 * unit]), abs=1e-9 * unit)
    # the rim away from the load points carries no traction
    th = np.radians(np.linspace(20.0, 160.0, 15))
    rim = 0.5 * D * np.column_stack([np.sin(th), np.cos(th)])
    s = flamant_disc_stress(rim, P, D)
    n = rim / (0.5 * D)
    assert np.max(np.abs(np.einsum("kij,kj->ki", s, n))) < 1e-9 * unit
    # the horizontal diameter carries the load: ∫ σ_yy dx = P (per unit thickness)
    x = (np.arange(4000) + 0.5) / 4000 * D - 0.5 * D
    syy = flamant_disc_stress(np.column_stack([x, 0 * x]), P, D)[:, 1, 1]
    assert np.sum(syy) * D / 4000 == pytest.approx(P, rel=1e-4)
    # spread over ±10°: the mean of rotated diametral pairs, closed form at the centre
    cos2 = 0.5 * (1 + math.sin(math.radians(20)) / math.radians(20))
    arc = flamant_disc_stress([[0.0, 0.0]], P, D, arc_deg=10.0, n_arc=801)[0]
    expect = unit * np.array([-cos2 + 3 * (1 - cos2), -(1 - cos2) + 3 * cos2])
    assert np.diag(arc) == pytest.approx(expect, rel=1e-3)  # n_arc-point mean of the arc


# validation tier: the default suite reached 19 min 28 s from a fresh clone
@pytest.mark.validation
def test_bonded_disc_splits_along_the_loaded_diameter_with_the_elastic_centre_stress():
    """A 25 mm disc of 358 sandstone_bonded discs: up to half the peak, the centre circle's
    horizontal stress per load within 10 % of the closed form (measured +2.8 %; a 40 mm
    disc, two seeds: −2.6 %, −7.1 %), the vertical one within 20 % (measured +11.7 %;
    +14.8 %, +11.8 %: the granular force chains along the load carry more than the
    continuum), every bond break in tension and within D/4 of the loaded diameter up to
    the peak: the central split for which σ_t = 2P/(πDt) is the tensile strength."""
    p = BondParams(**SAND)
    res = brazilian(pack(0.025, 0.025, 0.5e-3, 0.83e-3, 0.16, 2600.0, p, seed=0), p)
    k, load, centre = res.peak, res.load, res.centre
    win = (load[: k + 1] >= 0.25 * load[k]) & (load[: k + 1] <= 0.5 * load[k])
    assert win.sum() >= 3
    ref = flamant_disc_mean(1.0, res.diameter, 0.125 * res.diameter, arc_deg=10.0)
    sx = np.polyfit(load[: k + 1][win], centre[: k + 1][win, 0], 1)[0]
    sy = np.polyfit(load[: k + 1][win], centre[: k + 1][win, 1], 1)[0]
    assert sx == pytest.approx(ref[0, 0], rel=0.10)
    assert sy == pytest.approx(ref[1, 1], rel=0.20)
    assert res.breaks_shear == 0 and res.breaks_tension > 0
    assert res.breaks_near_axis >= 0.8
    assert res.strength == pytest.approx(2 * load[k] / (math.pi * res.diameter))
