"""The single-hole blast model (rockblast.dem.blast_model) at a small size: discs 25–37.5 mm
(scaled up from the paper's 5–7.5 mm), a 1.2 m block (the paper's 10 m), the paper's hole
a = 14.3 cm, in-situ 5 MPa by servo walls, viscous boundary, particle expansion with the
cosine pulse at 10 MPa (elastic: no bond breaks) and ΔT scaled with the block (c ΔT/L ≈
5.6, the paper's 10 ms on 10 m).

References: Kirsch's static field (its mean stress (σ_r + σ_θ)/2 = σ0 at every r) and
the attenuation law σ_r = P (r/a)^−α, α = 2 ± λ (Cui et al. 2023), both averaged over the
measuring rings' area. Tolerances: the ring measure reads the static mean stress +11–12 %
high in this packing (measured; 15 % allowed), and the block is small: a quasi-static
pressure in a thick-walled cylinder of outer radius b gives σ_r = P a²/(b² − a²)(b²/r² −
1), the law times f_b = (1 − r²/b²)/(1 − a²/b²) (Lamé; b = L/2 ASSUMED for the square),
so each ring's peak must lie in [0.85 f_b σ_shock, 1.15 σ_wave]."""

import numpy as np
import pytest

from conftest import sandstone_micro
from rockblast.dem.blast_model import Hole, attenuation, build, kirsch
from rockblast.dem.bonded import BondParams
from rockblast.dem.expansion import CosinePulse, radial_force
from rockblast.dem.measure import ring_stress
from rockblast.dem.specimen import pack
from rockblast.errors import InputError

SAND = sandstone_micro()
# sandstone_bonded's E, ν from the uniaxial test of docs/dem.md (65.3 GPa, 0.14)
E_MACRO, NU = 65.3e9, 0.14
A, P, S0 = 0.143, 10e6, 5e6


def _ring_mean(fun, r1, r2, n=400):
    """Area average of fun(r) over the ring r1 ≤ r < r2."""
    r = np.linspace(r1, r2, n)
    return float(np.trapezoid(fun(r) * r, r) / np.trapezoid(r, r))


def _pack(size, seed=1):
    return pack(size, size, 0.025, 0.0375, 0.16, 2600.0, BondParams(**SAND), seed=seed,
                sigma0=1e6)  # fmt: skip


@pytest.fixture(scope="module")
def block():
    return _pack(1.2)


def run_single_hole(size, period, rings, sp):
    """Build the model on the packed ``sp``, record the rings' σ_r, σ_θ over 0.75 ΔT (past
    the peak at ΔT/2); returns the model, the static ring stresses and the peaks of the
    σ_r increase."""
    p = BondParams(**SAND)
    c = (size / 2, size / 2)
    hole = Hole(c, A, CosinePulse(P, period))
    model = build(size, size, p, 2600.0, 0.025, 0.0375, [hole], E_MACRO, NU, specimen=sp)
    s = model.system
    dt = s.stable_dt()
    static = np.array([ring_stress(s, c, *rg) for rg in rings])
    hist = []
    while s.time < 0.75 * period:
        s.advance(10, dt)  # 10 µs: ΔT/120
        hist.append([ring_stress(s, c, *rg) for rg in rings])
    peaks = (np.array(hist) - static[None])[:, :, 0].max(axis=0)
    return model, static, peaks


def check_against_the_law(size, rings, static, peaks, tol=0.15):
    b = size / 2
    for (r1, r2), (sr0, st0), peak in zip(rings, static, peaks, strict=True):
        assert 0.5 * (sr0 + st0) == pytest.approx(S0, rel=tol)  # Kirsch: mean stress σ0
        kr = _ring_mean(lambda r: kirsch(S0, A, r)[0], r1, r2)
        assert sr0 == pytest.approx(kr, rel=tol)
        wave = _ring_mean(lambda r: attenuation(P, r, A, NU, "wave")[0], r1, r2)
        shock = _ring_mean(lambda r: attenuation(P, r, A, NU, "shock")[0], r1, r2)
        rm = 0.5 * (r1 + r2)
        f_b = (1 - rm**2 / b**2) / (1 - A**2 / b**2)
        assert (1 - tol) * f_b * shock < peak < (1 + tol) * wave


def test_single_hole_peak_radial_stress_follows_the_attenuation_law(block):
    """Measured (seed 1, 394 discs): static ring mean stress 5.55, 5.60 MPa (σ0 = 5),
    σ_r 3.47, 4.69 MPa against Kirsch's 3.32, 4.32; peak σ_r increase 3.56 MPa at
    r/a = 1.3–2.2 (law: 3.59 wave α = 1.87, 3.15 shock α = 2.13) and 1.05 MPa at
    r/a = 2.2–3.2 (law 1.54, 1.20; f_b = 0.61 there)."""
    rings = [(0.18, 0.32), (0.32, 0.46)]
    model, static, peaks = run_single_hole(1.2, 1.2e-3, rings, block)
    assert np.allclose(model.in_situ, S0, rtol=0.02)
    assert not model.system.breaks["i"]
    check_against_the_law(1.2, rings, static, peaks)


@pytest.mark.validation
@pytest.mark.xfail(strict=True, reason="far field decays faster than the law (docs/dem.md)")
def test_single_hole_attenuation_on_a_larger_block():
    """2.4 m block (1554 discs, ≈ 2 min), ΔT = 2.4 ms, rings to r/a ≈ 4. Measured (seed
    1): static ring mean 5.82, 5.44, 5.68 MPa; peak σ_r increase 3.26, 1.08, 0.32 MPa
    against the law's 3.59/3.15, 1.54/1.20, 0.86/0.62 (wave/shock): the outer ring is
    half the shock-zone law, below the band. A quasi-static run (ramp, local damping 0.7)
    gives the same far field (0.33 MPa; Lamé 0.73) with either hole loading, so it is the
    assembly's response (or the ring measure), not the loading; with 0.5 MPa in situ the
    quasi-static far field decays as r⁻² (docs/dem.md): an open issue."""
    rings = [(0.18, 0.32), (0.32, 0.46), (0.46, 0.60)]
    model, static, peaks = run_single_hole(2.4, 2.4e-3, rings, _pack(2.4))
    check_against_the_law(2.4, rings, static, peaks)


def test_two_holes_fire_with_their_delays(block):
    """Two holes 0.5 m apart, the second 0.2 ms late: before its delay it puts no force on
    the rock, after it each hole's total radial force is its own P(t − Δt)·2πa·t."""
    p = BondParams(**SAND)
    hist = CosinePulse(P, 0.6e-3)
    holes = [Hole((0.35, 0.6), A, hist), Hole((0.85, 0.6), A, hist, delay=0.2e-3)]
    model = build(1.2, 1.2, p, 2600.0, 0.025, 0.0375, holes, E_MACRO, NU, specimen=block)
    s, k1, k2 = model.system, len(model.boundary), len(model.boundary) + 1
    dt = s.stable_dt()
    s.advance(int(0.15e-3 / dt), dt)
    assert not s._load_f[k2].any() and radial_force((0.35, 0.6), s.state.x, s._load_f[k1]) > 0
    s.advance(int(0.15e-3 / dt), dt)
    for k, h in ((k1, model.holes[0]), (k2, model.holes[1])):
        total = radial_force(h.center, s.state.x, s._load_f[k])
        assert total == pytest.approx(h.target(s.time), rel=1e-9)
    assert model.holes[1].pressure(s.time) == hist(s.time - 0.2e-3)


def test_model_input_is_named():
    p = BondParams(**SAND)
    with pytest.raises(InputError, match="holes"):
        build(1.0, 1.0, p, 2600.0, 0.025, 0.0375, [], E_MACRO, NU)
    far = Hole((0.05, 0.5), A, CosinePulse(P, 1e-3))
    with pytest.raises(InputError, match="holes"):
        build(1.0, 1.0, p, 2600.0, 0.025, 0.0375, [far], E_MACRO, NU)
    with pytest.raises(InputError, match="method"):
        Hole((0.5, 0.5), A, CosinePulse(P, 1e-3), method="other")


def test_laws_of_the_reference():
    """α = 2 ± λ with λ = 0.8ν/(1 − 0.8ν); Kirsch at the wall: σ_r = 0, σ_θ = 2σ0."""
    sr, st, alpha = attenuation(4e9, 2 * A, A, 0.188, "wave")
    lam = 0.8 * 0.188 / (1 - 0.8 * 0.188)
    assert alpha == pytest.approx(2 - lam) and sr == pytest.approx(4e9 * 2 ** -(2 - lam))
    assert st == pytest.approx(-lam * sr)
    assert attenuation(4e9, A, A, 0.188, "shock")[2] == pytest.approx(2 + lam)
    assert kirsch(S0, A, A) == pytest.approx((0.0, 2 * S0))
    assert kirsch(S0, A, 1e3 * A) == pytest.approx((S0, S0), rel=1e-5)
