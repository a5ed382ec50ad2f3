"""The steady hand-off criterion (rockblast.analysis.steady) on closed-form histories.

Face clusters pushed to their steady speed follow v = V(1 − e^{−(t − t0)/τ}) (the form
the face analysis is verified on); the criterion is judged at snapshots 1 ms apart. What
it promises: where it lets the near field hand off, the steady velocity and the 99 %
response time read from the record so far are those a much longer record gives; while
the rock is still driven (kinetic energy growing) or a cluster is still accelerating, it
does not."""

import numpy as np
import pytest

from rockblast.analysis.face import face_response
from rockblast.analysis.steady import flat_fraction, plateau_age, steady_reason

DT = 5e-5  # monitor sampling (s)


def history(V, tau, t0, t_end, noise=0.0, seed=0):
    t = np.arange(0.0, t_end, DT)
    s = np.where(t > t0, V * (1.0 - np.exp(-(t - t0) / tau)), 0.0)
    s = s + noise * V * np.random.default_rng(seed).standard_normal(t.size)
    v = np.stack([s * np.cos(0.3), s * np.sin(0.3)], axis=1)  # launched 17° up
    return t, v


CLUSTERS = [(21.0, 2.0e-3, 3.0e-3), (15.0, 3.5e-3, 4.0e-3), (12.5, 5.0e-3, 5.5e-3)]


def first_stop(span, tol=0.01, noise=0.0, growth=0.0, t_end=0.2):
    """First snapshot (1 ms apart) at which the criterion accepts; the full histories."""
    full = [history(V, tau, t0, t_end, noise, k) for k, (V, tau, t0) in enumerate(CLUSTERS)]
    t_e = np.arange(0.0, t_end, 1e-3)
    ek = sum(0.5 * V**2 * (1 - np.exp(-np.maximum(t_e - t0, 0) / tau)) ** 2
             for V, tau, t0 in CLUSTERS) * (1.0 + growth * t_e)  # fmt: skip
    for now in t_e[1:]:
        upto = [(t[t <= now], v[t <= now]) for t, v in full]
        kin = (t_e[t_e <= now], ek[t_e <= now])
        reason = steady_reason(now, upto, kin, span, tol)
        if reason is not None:
            return now, full, reason
    return None, full, None


@pytest.mark.parametrize("noise", [0.0, 0.003])
def test_hand_off_reads_the_same_face_results_as_a_long_record(noise):
    now, full, reason = first_stop(span=0.01, noise=noise)
    assert now is not None and "steady" in reason
    # not before the slowest cluster's 99 % time plus the span (t0 + τ ln 100 + 10 ms)
    assert now >= 5.5e-3 + 5.0e-3 * np.log(100.0) + 0.01 - 1e-3
    # Against a 200 ms record: the steady speed within 0.3 %. The 99 % time is ill-conditioned
    # (a plateau mean δ low moves it by ≈ τ·δ/1 %), and the plateau mean of an exponential
    # approach is biased low by ≈ 1 %·τ/L: a fixed 60 ms record is 0.2–3 % early too; the
    # cut record (10 ms less plateau) may be at most 1.5 points worse than that.
    for t, v in full:
        long = face_response(t, v)
        cut = face_response(t[t <= now], v[t <= now])
        fixed = face_response(t[t <= 0.06], v[t <= 0.06])
        assert cut.steady_velocity == pytest.approx(long.steady_velocity, rel=3e-3)
        err = abs(cut.response_time / long.response_time - 1)
        assert err < 0.04 and err < abs(fixed.response_time / long.response_time - 1) + 0.015
    assert now < 0.06  # the kinetic energy (binding here) is flat to 1 % by 50 ms


# validation tier: the default suite reached 19 min 28 s from a fresh clone
@pytest.mark.validation
def test_no_hand_off_while_the_rock_is_still_driven():
    # kinetic energy growing 0.5 %/ms (20 % over 40 ms): never flat to 1 % over 10 ms
    now, _, _ = first_stop(span=0.01, growth=5.0)
    assert now is None


def test_no_hand_off_before_every_cluster_has_its_plateau_for_the_span():
    t, v = history(10.0, 5e-3, 2e-3, 0.06)
    s = np.hypot(v[:, 0], v[:, 1])
    assert plateau_age(t[t <= 4e-3], s[t <= 4e-3], 4e-3) == 0.0  # still on the ramp
    age = plateau_age(t, s, t[-1])
    assert 0.0 < age < t[-1] - 2e-3 - 5e-3 * np.log(100.0) + 2e-3
    short = [(t, v)]
    kin = (np.arange(0.0, 0.06, 1e-3), np.full(60, 1.0))
    assert steady_reason(float(t[-1]), short, kin, span=age + 1e-3) is None
    assert steady_reason(float(t[-1]), short, kin, span=age - 1e-3) is not None


def test_flat_fraction_needs_the_whole_span():
    t = np.arange(0.0, 0.02, 1e-3)
    assert flat_fraction(t, 1.0 + t, 0.019, 0.025) == np.inf  # record shorter than span
    assert flat_fraction(t, 1.0 + t, 0.019, 0.01) == pytest.approx(0.010 / 1.019, rel=1e-9)
