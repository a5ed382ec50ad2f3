"""Whole-blast benchmark: bundled example designs end to end, each in its own process.

    python benchmarks/whole_blast.py [--case el_aljibe:default --case mong_son:quick ...]
        [--threads 2] [--end-time "60 ms"] [--no-warm]

Each case ``NAME:PRESET`` (an example design and one of its presets) is run by
``rockblast.blast.run_blast`` (the path ``rockblast run`` takes) in a fresh Python process,
so that its peak resident memory is its own, after a warm-up of the same case to 1 ms
that compiles and caches the kernels (``--no-warm``: time a cold cache too). Prints one
JSON line per case: particles, steps, SPH phase time, wall time end to end (build, SPH,
flight, analysis, report), particle-updates/s over the SPH phase, peak RSS; and a table.
A speed figure is only one when nothing else runs on the machine: say so beside it.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_CASES = ("el_aljibe:default",)

_CHILD = r"""
import json, resource, sys, time
from rockblast.blast import run_blast
design, preset, out, end = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
end = None if end == "none" else float(end)
t0 = time.perf_counter()
s = run_blast(design, preset=preset, output=out, end_time=end)
wall = time.perf_counter() - t0
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
print(json.dumps({"wall_s": wall, "peak_rss_mb": rss, "particles": s.get("particles"),
                  "steps": s.get("steps"), "sph_s": s.get("wall_s"),
                  "sph_updates_per_s": s.get("particle_updates_per_s")}))
"""


def _child(design: Path, preset: str, out: Path, end: float | None, threads: int) -> dict:
    env = {**os.environ, "NUMBA_NUM_THREADS": str(threads)}
    cmd = [sys.executable, "-c", _CHILD, str(design), preset, str(out), str(end or "none")]
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    if res.returncode != 0:
        raise RuntimeError(f"{design.name}:{preset} failed:\n{res.stderr[-4000:]}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", action="append", help="NAME:PRESET (repeatable)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--end-time", type=float, default=None, help="seconds (default: design's)")
    ap.add_argument("--no-warm", action="store_true")
    args = ap.parse_args(argv)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for spec in args.case or DEFAULT_CASES:
            name, _, preset = spec.partition(":")
            design = ROOT / "examples" / f"{name}.toml"
            preset = preset or "default"
            if not args.no_warm:
                _child(design, preset, Path(tmp) / f"{name}-{preset}-warm", 1e-3, args.threads)
            r = _child(design, preset, Path(tmp) / f"{name}-{preset}", args.end_time, args.threads)
            r.update(case=f"{name}:{preset}", threads=args.threads)
            print(json.dumps(r))
            rows.append(r)
    print("| case | threads | particles | steps | SPH s | wall s | M updates/s | peak RSS MB |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r['case']} | {r['threads']} | {r['particles']:,} | {r['steps']:,} | "
            f"{r['sph_s'] or float('nan'):.0f} | {r['wall_s']:.0f} | "
            f"{(r['sph_updates_per_s'] or 0) / 1e6:.2f} | {r['peak_rss_mb']:.0f} |"
        )


if __name__ == "__main__":
    main()
