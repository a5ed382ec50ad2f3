"""Peak radial stress around a pulse-loaded cavity: slow pulse → Lamé's α = 2, fast → α ≈ 0.8.

verification/pulse_cavity.py puts Cui et al.'s (2023) half-cosine borehole pressure on
an empty cavity (the BoreholeWall/BoreholeLoad path) in linear-elastic rock. The reduced
slow case keeps Cui's ratio of pulse length to the model's crossing time (ΔT c_p/L ≈ 9.7
here with ΔT = 3 ms, L = 10a; 9.3 for ΔT = 10 ms, L = 5 m) at dx = a/6 and runs to 0.75 ΔT,
past the pulse's maximum at ΔT/2. Full runs: validation/attenuation_pulse.py.
"""

import functools

import numpy as np
import pytest

from rockblast.analysis.crush import fit_power_law
from rockblast.empirical.stresses import half_sine_pressure
from rockblast.verification.confined import run_confined
from rockblast.verification.pulse_cavity import (
    CUI_HOLE_RADIUS,
    circular_cavity_wall,
    clear_of_wall,
    peak_rows,
    pulse_cavity,
)
from rockblast.verification.setups import lattice

A = CUI_HOLE_RADIUS
SLOW_RINGS = (2.0, 2.5, 3.0, 4.0, 5.0)  # r/a, inner half of the L = 10a model
FAST_RINGS = (2.0, 3.0, 4.0, 5.0, 6.0, 8.0)


@functools.cache
def _slow():
    period = 3e-3
    case = pulse_cavity(
        a=A,
        dx=A / 6,
        extent=10 * A,
        period=period,
        t_end=0.75 * period,
        rings=[q * A for q in SLOW_RINGS],
    )
    run = run_confined(case)
    times, hist = run.times, run.hist
    return case, peak_rows(case, times, hist)


@functools.cache
def _fast():
    case0 = pulse_cavity(a=A, dx=A / 6, extent=10 * A, rings=[2 * A])
    period = 4.0 * A / case0.meta["c_p"]  # a wavelength of 4a: a short pulse
    case = pulse_cavity(
        a=A, dx=A / 6, extent=10 * A, period=period, rings=[q * A for q in FAST_RINGS]
    )
    run = run_confined(case)
    times, hist = run.times, run.hist
    return case, peak_rows(case, times, hist)


def _alpha(rows):
    return fit_power_law([r["r_a"] for r in rows], [r["peak"] for r in rows])[1]


def test_cavity_wall_faces_carry_the_projected_hole():
    """The staircase faces have normals along the axes and push outwards; the faces facing
    +x add up to the staircase's height (the cells of the column next to x = 0), within one
    spacing of a, and likewise for +y; the load is the given pulse."""
    dx = A / 6
    x = lattice([0.0, 0.0], [10 * A, 10 * A], dx)
    cavity = np.hypot(x[:, 0], x[:, 1]) < A
    wall = circular_cavity_wall(x, dx, cavity)
    rock = x[~cavity]
    assert np.all(np.abs(wall.normal).sum(axis=1) == 1.0)
    assert np.all(np.einsum("ij,ij->i", rock[wall.particle], wall.normal) > 0.0)
    for k in (0, 1):
        projected = float(np.sum(wall.area * wall.normal[:, k]))
        column = float(np.sum(cavity & (x[:, 1 - k] < dx))) * dx
        assert projected == pytest.approx(column, rel=1e-12)
        assert projected == pytest.approx(A, abs=dx)
    case = pulse_cavity(a=A, dx=dx, extent=10 * A, peak=2e6, period=1e-3, rings=[2 * A])
    load = case.loads[0]
    for t in (0.0, 2.5e-4, 5e-4, 1.2e-3):
        assert np.allclose(
            load.pressure(t, load.x0), half_sine_pressure(t, 2e6, 1e-3), rtol=1e-12, atol=1e-6
        )


# 87 s on 2 cores: behind the marker to keep the default suite under 20 minutes
@pytest.mark.validation
def test_slow_pulse_decays_as_lame():
    """Slow pulse: quasi-static, α = 2. Tolerance ±0.15: at the peak the ring medians scatter
    about Lamé by up to ~10 % over r/a = 2–5 (a factor 2.5 in r), a slope error of
    ln 1.1/ln 2.5 ≈ 0.10, plus what the dashpot edge at 10a takes off the outer rings.
    [1.85, 2.15] lies within 2 ± λ, so no separate comparison with Cui's 2 − λ (1.82) is
    made: any α that passes here is within 18 % of it."""
    case, rows = _slow()
    assert all(clear_of_wall(case, r["r"]) for r in rows)
    alpha = _alpha(rows)
    assert alpha == pytest.approx(2.0, abs=0.15)


# the slow run (_slow, ~90 s on 2 cores) is shared by these validation-tier checks only
@pytest.mark.validation
def test_slow_pulse_peaks_follow_the_load_at_lames_value():
    """Quasi-static: each ring peaks with the pressure (t_peak within 0.1 ΔT of ΔT/2) and at
    3a and 4a the peak is within 10 % of Lamé's P(t_peak)(a/r)² (ring-median scatter ≲ 5 %
    there; the edge is 2.5–3.3 ring radii away)."""
    case, rows = _slow()
    period = case.meta["period"]
    for r in rows:
        assert r["t_peak"] == pytest.approx(0.5 * period, abs=0.1 * period)
    checked = [r for r in rows if np.isclose(r["r_a"], [3.0, 4.0]).any()]
    assert len(checked) == 2
    for r in checked:
        assert r["peak"] == pytest.approx(r["lame"], rel=0.10)


def test_fast_pulse_decays_much_more_slowly():
    """A pulse 4a/c_p long launches a cylindrical wave: α ≈ 0.8 measured (as the confined
    JWL charge, docs/rht.md), far below Lamé's quasi-static 2; the bound α < 1.3 leaves
    room for the resolution, and the peak at 8a is several times Pm (a/r)²."""
    _, rows = _fast()
    alpha = _alpha(rows)
    assert alpha < 1.3
    far = rows[-1]
    assert far["peak"] > 3.0 * far["lame_max"]


@pytest.mark.validation
def test_fast_pulse_decays_more_slowly_than_the_slow_one():
    assert _alpha(_slow()[1]) - _alpha(_fast()[1]) > 0.6
