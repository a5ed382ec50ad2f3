"""Throughput of the Gray et al. (2001) elastic plate scaled to ~200,000 particles.

The case of PySPH's ``solid_mech.oscillating_plate`` with H = L = 0.2 m and
Δx = L/nx (nx = 400: 200,901 plate + 1,827 clamp particles), dt = 1e-6 s, a fixed
number of steps (docs/validation.md, "Speed"). ``run_rockblast`` measures rockblast;
a ``run_pysph`` with the same signature and result keys can be added beside it, and
``main`` prints every code it finds and the ratio.

    python benchmarks/oscillating_plate.py --nx 400 --steps 40 --threads 2
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import time


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def run_rockblast(nx: int = 400, steps: int = 40, threads: int = 2, dt: float = 1e-6) -> dict:
    """Build, compile (or load the cache), run ``steps`` steps; timings and counts."""
    import numba

    numba.set_num_threads(threads)
    rss0 = _peak_rss_mb()
    t0 = time.perf_counter()
    from rockblast.sph.solver import SPHSolver
    from rockblast.verification.setups import oscillating_plate

    t_import = time.perf_counter() - t0
    L = 0.2
    # The interpreter, NumPy, Numba and LLVM with every pass compiled occupy a fixed
    # ~150 MB whatever the size; a 20 x 20 plate stepped once measures that floor, so the
    # growth above it is what the particles cost (arrays, lists, build temporaries).
    # The first step of any case compiles (cold cache) or loads (warm) every pass; timing
    # it on the tiny plate is the "second start spends < 5 s compiling" figure.
    tc = time.perf_counter()
    tiny = oscillating_plate(dx=L / 20, L=L, H=L)
    SPHSolver(tiny.state, tiny.materials, tiny.config).step(dt)
    t_compile = time.perf_counter() - tc
    floor = _peak_rss_mb()  # a high-water mark: includes the compiler's transient peak
    case = oscillating_plate(dx=L / nx, L=L, H=L)
    t1 = time.perf_counter()
    solver = SPHSolver(case.state, case.materials, case.config)
    solver.step(dt)  # first step of the big case: neighbour lists, no compiling left
    t_setup = time.perf_counter() - t1
    t2 = time.perf_counter()
    c2 = time.process_time()
    for _ in range(steps):
        solver.step(dt)
    wall = time.perf_counter() - t2
    cpu = time.process_time() - c2
    solver.check()
    profile = _pass_profile(solver, steps, dt)
    n = solver.state.n
    nb = solver.neighbour_stats()
    state_mb = solver.state.nbytes() / 2**20
    lists_mb = (solver._idx.nbytes + solver._offsets.nbytes) / 2**20
    peak = _peak_rss_mb()
    return {
        "code": "rockblast",
        "particles": n,
        "steps": steps,
        "threads": threads,
        "wall_s": wall,
        "updates_per_s": n * steps / wall,
        "cpu_s": cpu,
        "updates_per_cpu_s": n * steps / cpu,
        "force_evaluations_per_step": 1,
        "neighbour_passes_per_step": 2,
        "mean_neighbours_listed": nb["mean_list"],
        "mean_neighbours": nb["mean_active"],
        "rebuilds": solver.rebuilds,
        "import_s": t_import,
        "compile_or_load_s": t_compile,
        "setup_s": t_setup,
        "state_mb": state_mb,
        "lists_mb": lists_mb,
        "peak_rss_mb": peak,
        "rss_growth_mb": peak - rss0,
        "runtime_floor_mb": floor,
        "bytes_per_particle_above_floor": (peak - floor) * 2**20 / n,
        "bytes_per_particle_arrays": (state_mb + lists_mb) * 2**20 / n,
        "profile_ms_per_step": profile,
    }


# The compiled passes of a step, by the module attribute the solver calls them through.
PASSES = (
    ("rockblast.sph.interactions", "kinematics"),
    ("rockblast.sph.interactions", "stress_forces"),
    ("rockblast.sph.update", "constitutive"),
    ("rockblast.sph.update", "kick_drift"),
    ("rockblast.sph.update", "kick"),
    ("rockblast.sph.update", "stable_dt"),
    ("rockblast.sph.neighbours", "build_lists"),
    ("rockblast.sph.neighbours", "max_drift"),
)


def _pass_profile(solver, steps: int, dt: float) -> dict:
    """Milliseconds per step in each compiled pass, from a second run of ``steps`` steps
    with each pass wrapped by a timer (the timed run above is left uninstrumented);
    ``other`` is the rest of the step (Python between the passes, boundaries, loads)."""
    import importlib

    spent = {f"{m.rsplit('.', 1)[1]}.{f}": 0.0 for m, f in PASSES}
    saved = []

    def timed(key, fn):
        def call(*args, **kw):
            t = time.perf_counter()
            out = fn(*args, **kw)
            spent[key] += time.perf_counter() - t
            return out

        return call

    for mod_name, fn_name in PASSES:
        mod = importlib.import_module(mod_name)
        saved.append((mod, fn_name, getattr(mod, fn_name)))
        setattr(mod, fn_name, timed(f"{mod_name.rsplit('.', 1)[1]}.{fn_name}", saved[-1][2]))
    try:
        t0 = time.perf_counter()
        for _ in range(steps):
            solver.step(dt)
            solver.stable_dt()
        total = time.perf_counter() - t0
    finally:
        for mod, fn_name, fn in saved:
            setattr(mod, fn_name, fn)
    out = {k: 1e3 * v / steps for k, v in spent.items()}
    out["other"] = 1e3 * total / steps - sum(out.values())
    return out


def _pysph_python() -> str | None:
    """An interpreter with PySPH: $PYSPH_PYTHON, or this one if it imports pysph."""
    exe = os.environ.get("PYSPH_PYTHON")
    if exe:
        return exe
    try:
        import pysph  # noqa: F401
    except ImportError:
        return None
    return sys.executable


def run_pysph(nx: int = 400, steps: int = 40, threads: int = 2, dt: float = 1e-6) -> dict:
    """PySPH's ElasticSolidsScheme on the same plate (benchmarks/pysph_plate.py), run in
    its own interpreter with OMP_NUM_THREADS = threads; PySPH's own "Run took" time."""
    import subprocess

    exe = _pysph_python()
    if exe is None:
        raise ImportError("PySPH not installed (pip install pysph, or set PYSPH_PYTHON)")
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "pysph_plate.py")
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    out = subprocess.run(
        [exe, script, str(nx), str(steps)],
        capture_output=True,
        text=True,
        env=env,
        check=True,
        cwd=os.environ.get("TMPDIR", "/tmp"),
    )
    r = json.loads(out.stdout.strip().splitlines()[-1])
    wall = r["run_s"] or r["wall_s"]
    return {
        "code": "pysph",
        "particles": r["particles"],
        "steps": steps,
        "threads": threads,
        "wall_s": wall,
        "updates_per_s": r["particles"] * steps / wall,
        "force_evaluations_per_step": 2,
    }


RUNNERS = {"rockblast": run_rockblast, "pysph": run_pysph}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nx", type=int, default=400)
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", str(args.threads))
    results = {}
    for name, fn in RUNNERS.items():
        try:
            results[name] = fn(nx=args.nx, steps=args.steps, threads=args.threads)
        except ImportError as exc:  # e.g. PySPH not installed
            print(f"{name}: skipped ({exc})", file=sys.stderr)
    if args.json:
        print(json.dumps(results))
        return 0
    for name, r in results.items():
        print(f"{name}: {r['particles']} particles, {r['steps']} steps, {r['threads']} threads")
        print(f"  wall {r['wall_s']:.3f} s -> {r['updates_per_s'] / 1e6:.2f} M particle-updates/s")
        for k, v in r.items():
            if k == "profile_ms_per_step":
                print("  profile (ms per step): " + ", ".join(f"{p} {t:.2f}" for p, t in v.items()))
            elif k not in ("code", "particles", "steps", "threads", "wall_s", "updates_per_s"):
                print(f"  {k}: {v:.4g}" if isinstance(v, float) else f"  {k}: {v}")
    if "rockblast" in results and "pysph" in results:
        ratio = results["rockblast"]["updates_per_s"] / results["pysph"]["updates_per_s"]
        print(f"ratio rockblast/pysph: {ratio:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
