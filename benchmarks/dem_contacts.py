"""Throughput of the disc DEM: contact-updates per second on a dense packing in a box.

The packing: ``n`` discs, radii uniform in [r_min, r_max] from ``seed``, placed at random in
a square box at area fraction 0.8, overlaps removed geometrically (rockblast.dem.separate),
then settled under gravity for ``--settle`` steps by rockblast and put at rest (more than
2,000 discs: copies of a 2,000-disc packing side by side, :func:`packing`): a dense
packing with about 0.9 contacts per disc (a mean coordination of 1.8). The timed run
starts from it at rest and steps ``steps`` times at a fixed step (1/25 of the contact
time of two of the lightest discs) under gravity: granite-like density, k_n 5 MN/m per
metre, e 0.5, μ 0.5, no rolling resistance, the box's bottom and side walls. Each case
runs in its own interpreter so that its peak memory (a high-water mark) is its own; the
runtime floor (interpreter, NumPy, Numba, the compiled loop) is measured on 20 discs
stepped twice, and the growth above it is what the discs cost. The wall time is that of
the stepping loop only (compile, load and set-up are reported apart); contacts are
counted from the positions (kratos_dem.count_contacts) at the start and after each fifth
of the steps, outside the timing, and averaged. ``--cell max`` runs rockblast with a
search cell of twice the largest radius instead of its default (:func:`run`).

    python benchmarks/dem_contacts.py --n 2000,20000 --steps 500,50 --threads 2 --repeat 2

With ``KRATOS_PYTHON=/path/to/python`` (an interpreter with KratosMultiphysics and its
DEMApplication) the same packing also runs in Kratos (benchmarks/kratos_dem.py; how the
parameters are matched is in its docstring) and the ratio is printed.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from kratos_dem import NU, count_contacts  # noqa: E402

RHO, KN, E, MU = 2650.0, 5.0e6, 0.5, 0.5
R_MIN, R_MAX = 0.010, 0.015
G = (0.0, -9.81)
# Kratos' 2D linear law has k_t = k_n (1 − ν)/(1 − ν/2) and c_t = 2γ√(m* k_t): the same here
KT = (1.0 - NU) / (1.0 - 0.5 * NU)


def _peak_rss_mb() -> float:
    """This process's peak resident memory (MiB): VmHWM, not getrusage's ru_maxrss, which
    a child keeps from the parent it was forked from across exec (Linux)."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _system(x, r, width):
    from rockblast.dem import ContactParams, DEMSystem, chain, discs

    par = ContactParams(kn=KN, restitution=E, friction=MU, kt_ratio=KT, ct_ratio=KT**0.5)
    top = 10.0 * float(np.max(x[:, 1]))
    walls = chain([[0.0, top], [0.0, 0.0], [width, 0.0], [width, top]])
    return DEMSystem(discs(x, r, RHO), par, walls, gravity=G)


def packing(n: int, seed: int, settle_steps: int, path: str, tile: int = 2000) -> dict:
    """Build the packing (module docstring) and save it to ``path`` (npz). More than
    ``tile`` discs: the packing of n/k discs (k = ⌈n/tile⌉) repeated k times side by side
    in a box k times as wide (settling a large box is what the benchmark measures, not
    what it should wait for)."""
    from rockblast.dem import separate

    k = -(-n // tile)
    if n % k:
        raise ValueError(f"n = {n} is not a multiple of the {k} tiles")
    m = n // k
    rng = np.random.default_rng(seed)
    r = rng.uniform(R_MIN, R_MAX, m)
    width = float(np.sqrt(np.sum(np.pi * r**2) / 0.8))
    x = np.column_stack([rng.uniform(0, width, m), rng.uniform(0, width, m)])
    x[:, 0] = np.clip(x[:, 0], r, width - r)
    x[:, 1] = np.maximum(x[:, 1], r)
    s = _system(x, r, width)
    sweeps = separate(s.state, s.walls, sweeps=300, tol=1e-3)
    s = _system(s.state.x, r, width)
    dt = s.stable_dt()
    s.advance(settle_steps, dt)
    s.check()
    x = np.vstack([s.state.x + [i * width, 0.0] for i in range(k)])
    out = dict(x=x, r=np.tile(r, k), width=k * width, rho=RHO, kn=KN, e=E, mu=MU, dt=dt, g=G)
    np.savez(path, **out)
    return {"separate_sweeps": sweeps, "dt": dt, "width": k * width, "tiles": k}


def run(path: str, steps: int, threads: int, cell: str = "default", samples: int = 5) -> dict:
    """Time ``steps`` steps of the packing in ``path`` in this interpreter. ``cell`` "max":
    the search cell is set to twice the largest radius instead of rockblast's default
    (twice the 90th-percentile radius, the larger tenth of the discs then tested against
    all others: rockblast.dem.kernels.find_pairs), to show what that choice costs."""
    import numba

    numba.set_num_threads(threads)
    tc = time.perf_counter()
    rng = np.random.default_rng(1)
    tiny = _system(np.column_stack([np.arange(20) * 0.03 + 0.02, rng.uniform(0.02, 0.1, 20)]),
                   np.full(20, 0.012), 0.7)  # fmt: skip
    tiny.advance(2, tiny.stable_dt())
    t_compile = time.perf_counter() - tc
    floor = _peak_rss_mb()
    t1 = time.perf_counter()
    p = np.load(path)
    s = _system(p["x"], p["r"], float(p["width"]))
    if cell == "max":
        s._cell = 2.0 * float(np.max(p["r"])) * (1 + 1e-9)
    dt = float(p["dt"])
    t_setup = time.perf_counter() - t1
    counts, wall, done = [count_contacts(s.state.x, s.state.r)[0]], 0.0, 0
    c0 = time.process_time()
    for k in range(samples):
        c = steps // samples + (k < steps % samples)
        t2 = time.perf_counter()
        s.advance(c, dt)
        wall += time.perf_counter() - t2
        done += c
        counts.append(count_contacts(s.state.x, s.state.r)[0])
    cpu = time.process_time() - c0
    s.check()
    peak = _peak_rss_mb()
    n = s.state.n
    contacts = float(np.mean(counts))
    return {
        "code": "rockblast",
        "cell": cell,
        "particles": n,
        "steps": done,
        "threads": threads,
        "wall_s": wall,
        "cpu_s_incl_counting": cpu,
        "contacts_mean": contacts,
        "contacts_start_end": [counts[0], counts[-1]],
        "contact_updates_per_s": contacts * done / wall,
        "particle_updates_per_s": n * done / wall,
        "kinetic_end": s.kinetic_energy(),
        "mean_overlap_end": count_contacts(s.state.x, s.state.r)[1],
        "compile_or_load_s": t_compile,
        "setup_s": t_setup,
        "runtime_floor_mb": floor,
        "peak_rss_mb": peak,
        "bytes_per_particle_above_floor": (peak - floor) * 2**20 / n,
    }


def _json_line(cmd, **kw) -> dict:
    out = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if out.returncode:
        raise RuntimeError(f"{cmd[:3]} failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", default="2000,20000", help="disc counts, comma-separated")
    ap.add_argument("--steps", default="500,50", help="steps of each disc count")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=2, help="timings of each case")
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--settle", type=int, default=2000, help="settling steps of the packing")
    ap.add_argument("--kratos-search", default="1:0.0,10:0.002",
                    help="Kratos: search every K steps, tolerance T m; 'K:T[,K:T]'")  # fmt: skip
    ap.add_argument("--cell", default="default,max", help="rockblast search cells (run)")
    ap.add_argument("--case", help="run the packing in this npz file in this process")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    if args.case:
        print(json.dumps(run(args.case, int(args.steps), args.threads, args.cell)))
        return 0
    tmp = tempfile.mkdtemp()
    kratos = os.environ.get("KRATOS_PYTHON")
    results = []
    steps = [int(v) for v in args.steps.split(",")]
    for i, n in enumerate(int(v) for v in args.n.split(",")):
        nsteps = steps[min(i, len(steps) - 1)]
        path = os.path.join(tmp, f"pack{n}.npz")
        t0 = time.perf_counter()
        info = packing(n, args.seed, args.settle, path)
        info["packing_s"] = time.perf_counter() - t0
        for rep in range(args.repeat):
            for cell in args.cell.split(","):
                cmd = [sys.executable, __file__, "--case", path, "--steps", str(nsteps),
                       "--threads", str(args.threads), "--cell", cell]  # fmt: skip
                results.append(dict(_json_line(cmd), repeat=rep, **info))
            if kratos:
                # passive waiting: on a shared, oversubscribed machine libgomp's default
                # spinning made 2-thread Kratos steps 30 times slower than 1-thread ones
                env = dict(os.environ, OMP_NUM_THREADS=str(args.threads), OMP_WAIT_POLICY="PASSIVE")
                for ks in args.kratos_search.split(","):
                    k, tol = ks.split(":")
                    cmd = [kratos, os.path.join(HERE, "kratos_dem.py"), path, str(nsteps),
                           str(args.threads), k, tol]  # fmt: skip
                    results.append(dict(_json_line(cmd, env=env, cwd=tmp), repeat=rep))
    if args.json:
        print(json.dumps(results))
        return 0
    own = {}
    for r in results:
        tag = r["code"] + (
            f" (search every {r['search_every']})"
            if "search_every" in r
            else f" (cell {r['cell']})"
        )
        print(
            f"{tag}: {r['particles']} discs, {r['contacts_mean']:.0f} contacts, "
            f"{r['steps']} steps, wall {r['wall_s']:.2f} s -> "
            f"{r['contact_updates_per_s'] / 1e6:.3f} M contact-updates/s, "
            f"{r['bytes_per_particle_above_floor']:.0f} B/disc, "
            f"KE end {r['kinetic_end']:.4g} J/m, overlap {r['mean_overlap_end']:.4f} r"
        )
        if r["code"] == "rockblast":
            own[r["particles"], r["cell"]] = r["contact_updates_per_s"]
            continue
        for (n, cell), v in own.items():
            if n == r["particles"]:
                print(
                    f"  ratio rockblast (cell {cell})/kratos: {v / r['contact_updates_per_s']:.2f}"
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
