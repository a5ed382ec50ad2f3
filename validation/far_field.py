"""El Aljibe with an FEM far field against the all-SPH run, one after the other.

    NUMBA_NUM_THREADS=2 python validation/far_field.py [--preset quick] [--back "15 m"]
        [--bottom "7 m"] [--growth 1.1] [--back "12 m" --bottom "5 m" ...]
        [--coupling tie --coupling contact] [--friction 0.6]

Runs the bundled El Aljibe design twice at the same near-field resolution: particles
everywhere (``[far_field] method = "sph"``) and with the back and bottom layers as one-point
quadrilaterals tied to the particles (``method = "fem"``). Prints the face clusters'
steady velocity and response time side by side, the difference, and the wall time of
each run (compiled kernels cached by a warm-up run of each first, so that compilation
is not timed). Several placements (``--back``/``--bottom`` repeated, paired in order, the
last one reused) are compared against one all-particle run, each with every ``--coupling``
(``tie``, the default, or ``contact``: the far field as a frictional joint).
docs/validation.md holds the figures measured with it.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from rockblast.blast import run_blast
from rockblast.design import load_design
from rockblast.design.load import design_from_dict
from rockblast.units import parse_quantity

ROOT = Path(__file__).resolve().parents[1]


def _design(far: dict | None):
    d = load_design(ROOT / "examples" / "el_aljibe.toml")
    if far is None:
        return d
    data = d.to_dict()
    data["far_field"] = far
    return design_from_dict(data, base_dir=ROOT / "examples")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="quick")
    ap.add_argument("--back", action="append", help='e.g. "15 m" (repeatable)')
    ap.add_argument("--bottom", action="append", help='e.g. "5 m" (repeatable)')
    ap.add_argument("--growth", type=float, default=1.0)
    ap.add_argument("--coupling", action="append", choices=("tie", "contact"))
    ap.add_argument("--friction", type=float, default=0.6, help="contact friction μ")
    ap.add_argument("--end-time", default=None, help="e.g. '30 ms' (default: the design's)")
    args = ap.parse_args(argv)
    backs = args.back or ["15 m"]
    bottoms = args.bottom or ["7 m"]
    n = max(len(backs), len(bottoms))
    placements = [
        (backs[min(i, len(backs) - 1)], bottoms[min(i, len(bottoms) - 1)]) for i in range(n)
    ]
    end = None
    if args.end_time is not None:
        end = parse_quantity(args.end_time, "time", "--end-time")
    with tempfile.TemporaryDirectory() as tmp:
        ref = _timed(_design(None), args.preset, Path(tmp) / "sph", end)
        for (back, bottom), coupling in (
            (p, c) for p in placements for c in (args.coupling or ["tie"])
        ):
            far = {"method": "fem", "back": back, "bottom": bottom, "growth": args.growth}
            label = f"back {back}, bottom {bottom}, growth {args.growth}, {coupling}"
            if coupling == "contact":
                far.update(coupling="contact", friction=args.friction)
                label += f" (μ {args.friction})"
            out = Path(tmp) / f"fem-{back}-{bottom}-{coupling}"
            _compare(args.preset, label, ref, _timed(_design(far), args.preset, out, end))


def _timed(design, preset, out: Path, end):
    """One run after a warm-up (2 ms of blast) that compiles and caches its kernels."""
    run_blast(
        design, preset=preset, output=out.with_name(out.name + "-warm"), end_time=2e-3, report=False
    )
    t0 = time.perf_counter()
    s = run_blast(design, preset=preset, output=out, end_time=end, report=False)
    return s, time.perf_counter() - t0, _histories(out)


TIMES = (0.01, 0.02, 0.03, 0.045, 0.06)


def _histories(folder: Path) -> dict:
    """Face-cluster speed histories (t, |v|) from a run folder's monitors."""
    import h5py
    import numpy as np

    out = {}
    with h5py.File(folder / "monitors.h5", "r") as f:
        for name in f:
            h = f[name]["history"][...]
            if name.startswith("fragment") and h.shape[1] == 7:
                out[name] = (h[:, 0], np.hypot(h[:, 4], h[:, 5]))
    return out


def _speed_at(hist, t: float) -> float:
    import numpy as np

    return float(np.interp(t, *hist))


def _compare(preset, label, ref, run) -> None:
    (a, ta, ref_hist), (b, tb, run_hist) = ref, run
    print(f"El Aljibe, preset {preset}: far field all SPH vs FEM ({label})")
    print(
        f"particles {a['particles']} vs {b['particles']} "
        f"(+{b['far_field']['elements']} elements, "
        f"{b['far_field']['ghost_particles']} ghosts); steps {a['steps']} vs {b['steps']}"
    )
    print(
        "| cluster | height m | v SPH m/s | v FEM far field m/s | diff | t99 SPH ms | "
        "t99 FEM ms | diff |"
    )
    print("|---|---|---|---|---|---|---|---|")
    fa = {r["name"]: r for r in a["face"]}
    worst = 0.0
    for r in b["face"]:
        q = fa.get(r["name"])
        if q is None:
            continue
        dv = r["velocity_m_s"] / q["velocity_m_s"] - 1.0
        dt = r["response_time_ms"] / q["response_time_ms"] - 1.0
        worst = max(worst, abs(dv))
        print(
            f"| {r['name']} | {r['height_m']:.2f} | {q['velocity_m_s']:.2f} | "
            f"{r['velocity_m_s']:.2f} | {dv:+.1%} | {q['response_time_ms']:.2f} | "
            f"{r['response_time_ms']:.2f} | {dt:+.1%} |"
        )
    # Where a cluster finds no plateau (the gas still pushes at the end of the record) the
    # "steady" value is the flattest window's, which can move; the speed at fixed times is
    # the like-for-like comparison then.
    ha, hb = ref_hist, run_hist
    for name in sorted(hb):
        if name not in ha:
            continue
        cells = []
        for t in TIMES:
            sa, sb = _speed_at(ha[name], t), _speed_at(hb[name], t)
            cells.append(f"{sa:.2f} / {sb:.2f} ({sb / sa - 1:+.1%})")
        print(
            f"| {name} speed SPH / FEM at "
            + ", ".join(f"{t * 1e3:g}" for t in TIMES)
            + " ms | "
            + " | ".join(cells)
            + " |"
        )
    print(
        f"largest velocity difference {worst:.1%}; wall time {ta:.0f} s vs {tb:.0f} s "
        f"({ta / tb:.2f}x)",
        flush=True,
    )


if __name__ == "__main__":
    main()
