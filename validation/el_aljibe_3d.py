"""El Aljibe as a 3D slice of its row against the test: face response and energy partition.

    NUMBA_NUM_THREADS=1 python validation/el_aljibe_3d.py [--preset quick --preset coarse]
        [--charge-scaling equivalent_cavity|slot] [--av ALPHA BETA] [--end-time "60 ms"]

Runs ``examples/el_aljibe_3d.toml`` at each preset and prints, per face cluster, the
steady velocity and the 99 % response time beside the test's and the paper's 2D LS-DYNA
model's (published-cases.md §1), their errors and MAPE, and the share of the products'
work that ended as kinetic energy, artificial-viscosity heat and plastic work (from
``energy.csv``). ``--charge-scaling`` overrides the design's (``slot``: the 89 mm hole at
its own width between the cells). ``--av`` sets the rock's artificial-viscosity α and β (the
solver's default for solids is α = β = 1): a numerical sensitivity, not a model of the
rock. docs/validation.md holds the figures measured with it.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from rockblast.blast import run_blast
from rockblast.materials import table as material_table
from rockblast.report.references import EL_ALJIBE as REF
from rockblast.units import parse_quantity

ROOT = Path(__file__).resolve().parents[1]
DESIGN = ROOT / "examples" / "el_aljibe_3d.toml"


def _set_solid_av(alpha: float, beta: float) -> None:
    """Every solid's α, β in the solver's material table (the numerical sensitivity)."""
    add = material_table.MaterialTable._add

    def _add(self, i, m):
        add(self, i, m)
        if self.strength_id[i] != material_table.STRENGTH_NONE:
            self.props[i, material_table.ALPHA] = alpha
            self.props[i, material_table.BETA] = beta

    material_table.MaterialTable._add = _add


def _partition(folder: Path) -> dict:
    e = np.genfromtxt(folder / "energy.csv", delimiter=",", names=True)[-1]
    work = float(e["explosive_work_J"])
    return {
        "work_MJ": work / 1e6,
        "kinetic": float(e["kinetic_J"]) / work,
        "artificial": float(e["artificial_J"]) / work,
        "plastic": float(e["plastic_J"]) / work,
        "error": float(e["error_J"]) / float(e["input_J"]),
    }


def _table(summary: dict) -> tuple[float, float]:
    rows = {r["name"]: r for r in summary["face"]}
    v_err, t_err = [], []
    print(
        "| height m | burden m | v0 test | v0 LS-DYNA 2D | v0 rockblast | midway | "
        "t99 test | t99 LS-DYNA 2D | t99 rockblast |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for k in range(5):
        r, m = rows[f"fragment_{k + 1}"], rows.get(f"fragment_{k + 1}_mid")
        vt, tt = REF.velocity_test_m_s[k], REF.response_test_ms[k]
        v, t = r["velocity_m_s"], r["response_time_ms"]
        v_err.append(abs(v - vt) / vt)
        t_err.append(abs(t - tt) / tt)
        mid = "" if m is None else f"{m['velocity_m_s']:.2f}"
        print(
            f"| {REF.height_m[k]:.2f} | {REF.burden_m[k]:.2f} | {vt:.2f} | "
            f"{REF.velocity_model_m_s[k]:.2f} | {v:.2f} ({v / vt - 1:+.1%}) | {mid} | "
            f"{tt:.1f} | {REF.response_model_ms[k]:.1f} | {t:.1f} ({t / tt - 1:+.1%}) |"
        )
    return float(np.mean(v_err)), float(np.mean(t_err))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", action="append", help="repeatable; default quick")
    ap.add_argument("--charge-scaling", choices=("equivalent_cavity", "slot"), default=None)
    ap.add_argument("--av", nargs=2, type=float, metavar=("ALPHA", "BETA"), default=None)
    ap.add_argument("--end-time", default=None, help="e.g. '30 ms' (default: the design's)")
    ap.add_argument("--keep", default=None, help="folder to keep the run folders in")
    args = ap.parse_args(argv)
    if args.av is not None:
        _set_solid_av(*args.av)
    end = None if args.end_time is None else parse_quantity(args.end_time, "time", "--end-time")
    over = {} if args.charge_scaling is None else {"charge_scaling": args.charge_scaling}
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(args.keep or tmp)
        for preset in args.preset or ["quick"]:
            out = base / f"el_aljibe_3d-{preset}"
            t0 = time.perf_counter()
            s = run_blast(DESIGN, preset=preset, output=out, overrides=over, end_time=end)
            wall = time.perf_counter() - t0
            label = f"preset {preset}, {s['particles']:,} particles, {s['steps']:,} steps"
            label += f", {wall:.0f} s" + (f", AV α, β = {args.av}" if args.av else "")
            print(f"\nEl Aljibe 3D slice: {label}")
            v_mape, t_mape = _table(s)
            plateaus = sum(bool(r.get("plateau_found")) for r in s["face"])
            print(f"MAPE v0 {v_mape:.1%}, t99 {t_mape:.1%}; plateau {plateaus}/{len(s['face'])}")
            p = _partition(out)
            print(
                f"products' work {p['work_MJ']:.2f} MJ: kinetic {p['kinetic']:.1%}, "
                f"artificial viscosity {p['artificial']:.1%}, plastic {p['plastic']:.1%}; "
                f"energy error {p['error']:.2e} of the input"
            )


if __name__ == "__main__":
    main()
