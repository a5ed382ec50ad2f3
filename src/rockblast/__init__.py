"""rockblast: an open-source simulator of rock blasting.

Layers (see docs/architecture.md): ``design`` (blast-design input), ``materials``
(EOS, strength, library), ``empirical`` and ``ballistics`` (closed-form models),
``assembly`` (a case from a design), ``verification`` (verification set-ups), ``sph``
(solver), ``run`` (time loop), ``analysis``, ``io``, ``report``, ``study`` and ``cli``.

``rockblast.open_run(folder)`` reads a run folder back as arrays with units
(:mod:`rockblast.io.results`).
"""

__version__ = "0.1.0"


def __getattr__(name: str):
    """``rockblast.open_run(folder)``: a run folder as arrays with units
    (:mod:`rockblast.io.results`), imported on first use so ``import rockblast`` stays light."""
    if name in ("open_run", "RunResults"):
        from rockblast.io import results

        return getattr(results, name)
    raise AttributeError(f"module 'rockblast' has no attribute {name!r}")
