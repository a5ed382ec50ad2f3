"""When the near field has done its work: the steady hand-off criterion.

The SPH phase of a blast is followed until the face has reached its steady velocity and
the broken rock has stopped being driven, then the fragments are handed to the ballistic
flight. A fixed hand-off time either cuts the push short or steps the particles long after
anything changes; this criterion ends the phase from what the run has recorded, judged at
each snapshot (docs/analysis.md, "Steady hand-off"):

1. every face cluster's speed has a steady plateau (:func:`rockblast.analysis.face.plateau`,
   the fit the face results are read with, same tolerance) that began at least ``span``
   ago, so the steady velocity and the 99 % response time the analysis reports lie inside
   the record, with ``span`` of flat history behind them;
2. the kinetic energy of the rock changed by less than ``tolerance`` of its value over the
   last ``span``: the gas and the stress waves no longer push or brake it, what moves now
   moves ballistically.

ASSUMED (measured in docs/validation.md): a plateau ``span`` long and a kinetic energy flat
to ``tolerance`` over the same span mean the rest of the SPH record would not change the
face results or the flight by more than the resolution's own spread.
"""

from __future__ import annotations

import numpy as np

from rockblast.analysis.face import face_speed, plateau
from rockblast.errors import InputError


def plateau_age(t, v, now: float, tol: float = 0.01) -> float:
    """How long before ``now`` the steady plateau of the speed history (t, v) began
    (:func:`rockblast.analysis.face.plateau`); 0 while none is found."""
    try:
        p = plateau(t, v, tol=tol)
    except InputError:  # the record is still too short for a plateau window
        return 0.0
    return float(now - p.start) if p.found else 0.0


def flat_fraction(t, e, now: float, span: float) -> float:
    """Relative change (max − min)/max |e| of a history over the last ``span`` before
    ``now``; infinity until the record covers the span (or while e is zero)."""
    t, e = np.asarray(t, float), np.asarray(e, float)
    if t.size < 2 or t[0] > now - span:
        return float("inf")
    w = e[t >= now - span - 1e-12 * max(span, 1.0)]
    top = float(np.max(np.abs(w)))
    return float(np.ptp(w) / top) if top > 0 else float("inf")


def steady_reason(
    now: float, clusters, kinetic, span: float, tolerance: float = 0.01
) -> str | None:
    """Why the near field may hand off at ``now``, or None while it may not.

    ``clusters``: (t, v) histories of the face clusters (v: (n, dim) velocities);
    ``kinetic``: (t, E_K) of the rock. Conditions 1 and 2 of the module docstring."""
    ages = [plateau_age(t, face_speed(v), now, tolerance) for t, v in clusters]
    if not ages or min(ages) < span:
        return None
    change = flat_fraction(*kinetic, now, span)
    if not change < tolerance:
        return None
    return (
        f"steady: every face cluster on its plateau for ≥ {span * 1e3:g} ms "
        f"(youngest {min(ages) * 1e3:.1f} ms), kinetic energy within {change:.2%} over it"
    )
