"""Errors that the CLI turns into a clear message and exit status 2."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


def _folded(text: str) -> str:
    """Case and separators do not count when matching names ("Mong-Son ANFO" ~ mong_son_anfo)."""
    return text.lower().replace("-", "_").replace(" ", "_")


def near_names(name: object, candidates: Iterable[object], n: int = 3) -> list[str]:
    """The candidates closest to ``name``: a match up to case and separators first, else up
    to ``n`` spellings difflib rates at least 0.6 alike (Ratcliff–Obershelp similarity)."""
    cands = list(dict.fromkeys(str(c) for c in candidates))
    key = _folded(str(name))
    exact = [c for c in cands if _folded(c) == key]
    if exact:
        return exact[:1]
    folded = {}
    for c in cands:
        folded.setdefault(_folded(c), c)
    return [folded[m] for m in difflib.get_close_matches(key, list(folded), n=n, cutoff=0.6)]


def did_you_mean(name: object, candidates: Iterable[object], n: int = 3) -> str:
    """'; did you mean `anfo`?' for a near-miss name, or '' when nothing is close."""
    near = near_names(name, candidates, n)
    return f"; did you mean {', '.join(f'`{c}`' for c in near)}?" if near else ""


class InputError(ValueError):
    """Bad user input: names the field, the offending value and the reason.

    ``field`` is a dotted path into the design or material entry (``holes[0].diameter``).
    """

    def __init__(self, field: str, value: object, reason: str):
        self.field = field
        self.value = value
        self.reason = reason
        super().__init__(f"{field}: {reason} (got {value!r})")

    def as_dict(self) -> dict:
        """``{"field", "value", "reason"}`` for JSON output (value as given, or its repr)."""
        value = self.value
        if not isinstance(value, str | int | float | bool | list | dict | type(None)):
            value = repr(value)
        return {"field": self.field, "value": value, "reason": self.reason}


class InputErrors(ValueError):
    """Several input errors found at once; reported together so a user fixes them in one go."""

    def __init__(self, errors: list[InputError]):
        self.errors = list(errors)
        super().__init__("\n".join(str(e) for e in self.errors))


class InstabilityError(RuntimeError):
    """A run went unstable (NaN, inverted density, runaway velocity)."""

    def __init__(self, time: float, step: int, particles, materials, reason: str):
        self.time = time
        self.step = step
        self.particles = list(particles)
        self.materials = list(materials)
        self.reason = reason
        shown = ", ".join(str(p) for p in self.particles[:10])
        more = "" if len(self.particles) <= 10 else f" (+{len(self.particles) - 10} more)"
        super().__init__(
            f"unstable at t = {time:.6e} s (step {step}): {reason}; particles [{shown}]{more}; "
            f"materials {sorted(set(self.materials))}"
        )
