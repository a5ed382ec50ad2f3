"""Micro to macro: unconfined compression and direct tension of the library's bonded
rocks over packing seeds (rockblast.dem.material_test), the scatter reported.

    python validation/dem_calibration.py [--rocks sandstone_bonded limestone_bonded]
        [--seeds 0 1 2] [--tests compression tension biaxial] [--confinement 1 5]
        [--workers 2]

Each job packs a 0.03 m × 0.06 m specimen (radii 0.5–0.83 mm, porosity 0.16, locked-in
stress relaxed towards 1 MPa; dem/specimen.py) from its seed and loads it at the driver's
default rate (10 transit times per 10⁻⁴ strain); ``biaxial`` runs the biaxial driver
(rockblast.dem.biaxial: servo side walls at each ``--confinement`` σ3 in MPa, platens at
the same strain rate) to the peak. One job per (rock, seed, test), run in
separate processes with one Numba thread each. Prints one row per job and, per rock and
test, the mean and sample standard deviation; docs/dem.md holds the figures measured.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

WIDTH, HEIGHT, R_MIN, R_MAX, POROSITY, SIGMA0 = 0.03, 0.06, 0.5e-3, 0.83e-3, 0.16, 1e6


def job(rock: str, seed: int, test: str) -> dict:
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    from rockblast.dem.bonded import BondParams
    from rockblast.dem.material_test import uniaxial
    from rockblast.dem.specimen import pack
    from rockblast.materials.library import get_material

    mat = get_material(rock)
    params = BondParams.from_micro(mat.bonded)
    t0 = time.perf_counter()
    spec = pack(WIDTH, HEIGHT, R_MIN, R_MAX, POROSITY, mat.density, params, seed=seed,
                sigma0=SIGMA0)  # fmt: skip
    if test.startswith("biaxial"):
        res = _biaxial(spec, params, float(test.split(":")[1]) * 1e6)
    else:
        res = uniaxial(spec, params, tension=test == "tension")
    return {
        "rock": rock,
        "seed": seed,
        "test": test,
        "discs": int(spec.state.n),
        "porosity": spec.porosity,
        "locked_MPa": spec.locked_stress / 1e6,
        "strength_MPa": res.strength / 1e6,
        "E_GPa": res.modulus / 1e9,
        "nu": res.poisson,
        "peak_strain": res.peak_strain,
        "breaks": (res.breaks_tension, res.breaks_shear),
        "wall_s": time.perf_counter() - t0,
    }


def _biaxial(spec, params, sigma3):
    """The specimen between servo walls at σ3, compressed to past its peak; the result
    in the uniaxial driver's terms (strength = peak σ1, ν not measured)."""
    import math

    from rockblast.dem.biaxial import biaxial, enclosing_box
    from rockblast.dem.bonded import BondedDEMSystem
    from rockblast.dem.material_test import UniaxialResult, relaxed
    from rockblast.dem.servo import ServoBox
    from rockblast.dem.state import discs

    x, bonds = relaxed(spec, params)
    r = spec.state.r
    st = discs(x, r, spec.state.mass / (math.pi * r**2))
    kn = params.contact().kn
    servo = ServoBox(enclosing_box(st.x, st.r), sigma3, kn, max_speed=0.1)
    system = BondedDEMSystem(st, params, bonds=bonds, gravity=(0, 0), loads=[servo])
    c = math.sqrt(params.bond_modulus / float(np.mean(spec.state.mass / (math.pi * r**2))))
    rate = 1e-4 / (10.0 * spec.height / c)  # the uniaxial driver's rule
    res = biaxial(system, servo, rate=rate, max_strain=0.02, drop=0.7, chunk=50)
    kinds = system.breaks["kind"]
    return UniaxialResult(res.peak_axial, res.modulus, math.nan, res.peak_strain,
                          kinds.count("tension"), kinds.count("shear"), res.steps)  # fmt: skip


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rocks", nargs="+", default=["sandstone_bonded", "limestone_bonded"])
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    ap.add_argument("--tests", nargs="+", default=["compression", "tension"])
    ap.add_argument("--confinement", nargs="+", type=float, default=[1.0, 5.0], help="MPa")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args(argv)
    tests = [
        t for name in args.tests
        for t in ([f"biaxial:{c:g}" for c in args.confinement] if name == "biaxial" else [name])
    ]  # fmt: skip
    jobs = [(r, s, t) for r in args.rocks for t in tests for s in args.seeds]
    print("| rock | test | seed | discs | porosity | locked-in MPa | strength MPa | E GPa | ν "
          "| peak strain | breaks (t/s) | wall s |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    rows = []
    with ProcessPoolExecutor(args.workers) as pool:
        for out in pool.map(job, *zip(*jobs, strict=True)):
            rows.append(out)
            print(
                f"| {out['rock']} | {out['test']} | {out['seed']} | {out['discs']} | "
                f"{out['porosity']:.3f} | {out['locked_MPa']:.2f} | {out['strength_MPa']:.2f} | "
                f"{out['E_GPa']:.2f} | {out['nu']:.3f} | {out['peak_strain']:.2e} | "
                f"{out['breaks'][0]}/{out['breaks'][1]} | {out['wall_s']:.0f} |",
                flush=True,
            )
    print("\n| rock | test | seeds | strength MPa | E GPa | ν |")
    print("|---|---|---|---|---|---|")
    for rock in args.rocks:
        for test in tests:
            sel = [r for r in rows if r["rock"] == rock and r["test"] == test]
            if not sel:
                continue
            cells = []
            for key in ("strength_MPa", "E_GPa", "nu"):
                vals = [r[key] for r in sel if r[key] == r[key]]  # NaN: not measured
                if not vals:
                    cells.append("–")
                    continue
                sd = statistics.stdev(vals) if len(vals) > 1 else float("nan")
                cells.append(f"{statistics.mean(vals):.3g} ± {sd:.2g}")
            print(f"| {rock} | {test} | {len(sel)} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
