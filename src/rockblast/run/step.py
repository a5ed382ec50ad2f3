"""One guarded step, and an in-memory march built from it.

Every time loop of rockblast takes its steps through :func:`guarded_step`: the run loop
(``rockblast.run.loop``, which adds outputs, monitors and checkpoints) and the
verification set-ups that record their own histories in memory (:func:`march`). So a
verification run has the same dt control and the same instability guard as a blast: a
non-finite or non-positive stable step, a solver that does not advance by exactly dt, and
``solver.check()`` after every step all stop it with a diagnostic.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from rockblast.errors import InstabilityError


def choose_dt(remaining: float, dt_stable: float) -> tuple[float, bool]:
    """Step to take and whether it lands on the target. Two steps of ``remaining/2`` replace
    a full step followed by a sliver, which would waste a step and carry round-off. A target
    within 1e-6·dt beyond one stable step is reached in that step (the excess is round-off
    when the interval is a multiple of dt, and far inside any CFL safety factor)."""
    if remaining <= dt_stable * (1.0 + 1e-6):
        return remaining, True
    if remaining < 2.0 * dt_stable:
        return 0.5 * remaining, False
    return dt_stable, False


def guarded_step(
    solver, target: float, before: Callable[[float, float], None] | None = None
) -> tuple[float, float, bool]:
    """Advance ``solver`` by one step towards ``target`` (never past it); returns
    ``(dt, dt_stable, hit)``, ``hit`` when the step landed exactly on the target.
    ``before(dt, dt_stable)`` is called once dt is known, before the step (the run loop
    keeps both for its instability diagnostic, and its energy recorder starts the step).
    Raises :class:`InstabilityError` when the solver cannot give a stable step or its state
    fails ``solver.check()`` after the step."""
    t = solver.time
    dt_stable = float(solver.stable_dt())
    if not (np.isfinite(dt_stable) and dt_stable > 0.0):
        solver.check()
        raise InstabilityError(t, solver.step_count, [], [], f"stable_dt() returned {dt_stable!r}")
    dt, hit = choose_dt(target - t, dt_stable)
    if before is not None:
        before(dt, dt_stable)
    solver.step(dt)
    if abs(solver.time - (t + dt)) > 1e-9 * dt + 8 * np.spacing(t + dt):
        raise RuntimeError(
            f"solver.step({dt!r}) moved time from {t!r} to {solver.time!r} s; "
            "it must advance by exactly dt"
        )
    if hit and solver.time != target:
        try:  # land exactly on the target, not an ulp beside it
            solver.time = target
        except AttributeError:
            pass
    solver.check()
    return dt, dt_stable, hit


def march(
    solver,
    end_time: float,
    after_step: Callable[[object, int], None] | None = None,
    stops: Sequence[float] = (),
    at_stop: Callable[[object, float], None] | None = None,
) -> int:
    """Step ``solver`` to ``end_time`` through :func:`guarded_step`, landing exactly on each
    time in ``stops`` (then ``at_stop(solver, time)``); ``after_step(solver, k)`` after
    every step k = 1, 2, … Returns the number of steps. Nothing is written: this is the
    loop of set-ups that keep their records in memory."""
    targets = sorted(float(t) for t in stops if solver.time < t < end_time) + [float(end_time)]
    k = 0
    for target in targets:
        while solver.time < target:
            _, _, hit = guarded_step(solver, target)
            k += 1
            if after_step is not None:
                after_step(solver, k)
            if hit:
                break
        if at_stop is not None and target < end_time:
            at_stop(solver, target)
    return k
