"""The 50 MPa pulse cavity in kalatongke_ore (RHT) is a radially cracked zone, not Lamé.

The ring peaks of this case read 4–6 times Lamé's P(a/r)², which looked like the energy
defect of tests/test_energy_conservation_rht.py; it is not (in this case that fix leaves
kinetic energy, load work and ring peaks unchanged to 4 digits). At 50 MPa the Lamé hoop stress
at the wall is 50 MPa against a tensile pressure limit p_t*·fc of −2.9 MPa (rate-raised to
≈ −3.5 MPa): bands of particles at that limit, with q = 0 (the apex of the failure
surface), run from the wall to the edge along rays (2 bands at dx = a/4, 4 at a/6) and
split the rock into wedges that carry the radial load without hoop stress. Equilibrium
then gives σ_r = −P a/r (Kutter & Fairhurst 1971; verification.pulse_cavity.
cracked_zone_radial), 4a/r times Lamé. docs/rht.md gives the numbers.

Set-up: a = 0.1 m, L = 10a, ΔT = 3 ms (ΔT c_p/L = 17, quasi-static: the elastic rock of the
same K and G reads 1.05–1.22 × Lamé at 4a–5a with dx = a/2, 1.06–1.08 at a/4), read to
0.75ΔT, past the pulse's maximum.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from rockblast.verification.confined import run_confined
from rockblast.verification.pulse_cavity import (
    clear_of_wall,
    cracked_zone_radial,
    peak_rows,
    pulse_cavity,
)

A = 0.1
PEAK = 50e6
RINGS = (4.0, 5.0)  # r/a, clear of the wall layer at both resolutions


@functools.cache
def _rows(dx):
    period = 3e-3
    case = pulse_cavity(
        a=A,
        dx=dx,
        extent=10 * A,
        period=period,
        peak=PEAK,
        rock="kalatongke_ore",
        t_end=0.75 * period,
        rings=[q * A for q in RINGS],
    )
    run = run_confined(case)
    rows = peak_rows(case, run.times, run.hist)
    assert all(clear_of_wall(case, r["r"]) for r in rows)
    return rows


def _cracked_ratio(row):
    return row["peak"] / float(-cracked_zone_radial(row["r"], A, PEAK))


def test_cracked_zone_radial_is_the_equilibrium_of_hoop_free_wedges():
    """σ_r = −P a/r: −P at the wall and d(r σ_r)/dr = σ_θ = 0."""
    r = np.linspace(A, 10 * A, 50)
    s = cracked_zone_radial(r, A, PEAK)
    assert s[0] == pytest.approx(-PEAK)
    assert np.allclose(np.diff(r * s), 0.0, atol=1e-9 * PEAK * A)


@pytest.mark.parametrize("dx", [A / 2, A / 4])
def test_kalatongke_pulse_peaks_follow_the_cracked_zone_not_lame(dx):
    """At 4a and 5a the ring peaks are ≥ 3 × Lamé (measured 4.6–5.9) and within [0.8, 1.5]
    × P a/r (measured 1.11–1.37). The band: the elastic rock of this set-up reads up to
    1.22 × Lamé here at a/2 (scheme and edge), and the lattice-set crack pattern moves a
    ring median by ~20 % between resolutions (measured)."""
    for row in _rows(dx):
        assert row["peak"] > 3.0 * row["lame"]
        assert 0.8 < _cracked_ratio(row) < 1.5


def test_kalatongke_pulse_error_does_not_grow_with_refinement():
    """From dx = a/2 to a/4 the deviation from P a/r does not grow at either ring (by more
    than 0.05): measured 0.37 → 0.14 at 4a, 0.17 → 0.11 at 5a."""
    for coarse, fine in zip(_rows(A / 2), _rows(A / 4), strict=True):
        assert abs(_cracked_ratio(fine) - 1.0) <= abs(_cracked_ratio(coarse) - 1.0) + 0.05
