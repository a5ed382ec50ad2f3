"""Step time of the bonded DEM and its parts (contact search, contact forces, bonds, the
rest) on a packed specimen, at 1 and at 2 Numba threads.

The specimen: rockblast.dem.specimen.pack of a ``--size`` square box, discs 1–1.66 mm,
porosity 0.16, sandstone-like micro-parameters (those of tests/test_dem_fresh_process.py),
cached in ``--cache`` (an .npz; delete it to pack again). The timed model: that specimen
without walls or gravity, each disc given a random velocity of ``--speed`` m/s (seed 0), so
that contacts open and close, stepped ``--steps`` times by BondedDEMSystem.advance (the
compiled loop, rockblast.dem.bond_loop) after a warm-up of 20 steps that compiles. The parts
are timed apart on the state the run ends with, each kernel called ``--repeat`` times: the
search (kernels.find_pairs), the contact forces (kernels.pair_forces, the search's keys, the
run's history) and the bonds (bond_kernels.bond_forces, on a copy of the bond forces); the
rest is the step time less those. The runs at 1 and 2 threads start from the same state
and their results are compared bit for bit (the kernels' sums do not depend on the thread
count); ``--save`` keeps the first one's end state, to compare two versions of the code.

    python benchmarks/dem_step_parts.py --size 0.14 --steps 400
"""

from __future__ import annotations

import argparse
import copy
import os
import time

import numba
import numpy as np

from rockblast.dem import bond_kernels, kernels
from rockblast.dem.bonded import BondedDEMSystem, BondParams, Bonds
from rockblast.dem.specimen import pack
from rockblast.dem.state import discs

PARAMS = BondParams(
    effective_modulus=51e9, stiffness_ratio=1.0, friction=1.0, bond_modulus=42e9,
    bond_stiffness_ratio=1.0, tensile_strength=30e6, cohesion=350e6, friction_angle=65.0,
)  # fmt: skip
RHO = 2600.0


def specimen(size, cache):
    """(x, r, bonds) of the packed specimen, from ``cache`` when it is there."""
    if cache and os.path.exists(cache):
        z = np.load(cache)
        bonds = Bonds(z["pair"], z["force"], z["geo"], z["strength"])
        return z["x"], z["r"], bonds
    t0 = time.perf_counter()
    sp = pack(size, size, 1.0e-3, 1.66e-3, 0.16, RHO, PARAMS, seed=3)
    print(f"packed {sp.state.n} discs in {time.perf_counter() - t0:.1f} s")
    b = sp.bonds
    if cache:
        np.savez(cache, x=sp.state.x, r=sp.state.r, pair=b.pair, force=b.force, geo=b.geo,
                 strength=b.strength)  # fmt: skip
    return sp.state.x, sp.state.r, b


def model(x, r, bonds, speed):
    st = discs(x.copy(), r.copy(), RHO)
    st.v[:] = np.random.default_rng(0).normal(0.0, speed, st.v.shape)
    return BondedDEMSystem(st, PARAMS, bonds=copy.deepcopy(bonds), gravity=(0.0, 0.0),
                           check=False)  # fmt: skip


def _best(fn, repeat):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def parts(sys_, repeat):
    """Seconds per call of the search, the contact forces and the bonds (best of
    ``repeat``) on the system's present state."""
    s, b = sys_.state, sys_.bonds
    n = s.n
    act = np.ones(n, np.uint8)
    keys = kernels.find_pairs(s.x, s.r, act, sys_._cell)
    t_search = _best(lambda: kernels.find_pairs(s.x, s.r, act, sys_._cell), repeat)

    def contacts():
        f, tq, fd, td, en = (
            np.zeros((n, 2)),
            np.zeros(n),
            np.zeros((n, 2)),
            np.zeros(n),
            np.zeros(2),
        )
        kernels.pair_forces(
            s.x, s.v, s.w, s.r, sys_._inv_m, sys_._inv_i, keys, sys_.pairs, sys_.pair_xi,
            sys_.pair_mk, sys_._par, s.group, sys_._dt, f, tq, fd, td, en,
        )  # fmt: skip

    def bonds():
        f, tq, en = np.zeros((n, 2)), np.zeros(n), np.zeros(2)
        bond_kernels.bond_forces(
            s.x, s.v, s.w, s.r, b.pair, b.force.copy(), b.geo, b.strength, sys_._dt, f, tq, en
        )

    contacts()
    bonds()
    return t_search, _best(contacts, repeat), _best(bonds, repeat), keys.size


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=float, default=0.14)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--speed", type=float, default=0.05)
    ap.add_argument("--repeat", type=int, default=20)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--cache", default="/tmp/dem_step_parts_specimen.npz")
    ap.add_argument("--save", help="an .npz for the first thread count's end state (to compare "
                    "two versions of the code bit for bit)")  # fmt: skip
    a = ap.parse_args()
    x, r, bonds = specimen(a.size, a.cache)
    base = model(x, r, bonds, a.speed)
    dt = base.stable_dt()
    base.advance(20, dt)  # compiles
    results = {}
    for nt in (int(t) for t in a.threads.split(",")):
        numba.set_num_threads(nt)
        m = copy.deepcopy(base)
        t0 = time.perf_counter()
        m.advance(a.steps, dt)
        step = (time.perf_counter() - t0) / a.steps
        ts, tc, tb, nk = parts(m, a.repeat)
        rest = step - ts - tc - tb
        print(
            f"{nt} thread(s): {m.state.n} discs, {nk} contacts, {m.bonds.n} bonds, "
            f"{len(m.breaks['i'])} broken; step {1e3 * step:.3f} ms = search "
            f"{1e3 * ts:.3f} ({ts / step:.0%}) + contacts {1e3 * tc:.3f} ({tc / step:.0%}) + "
            f"bonds {1e3 * tb:.3f} ({tb / step:.0%}) + rest {1e3 * rest:.3f} ({rest / step:.0%})"
        )
        results[nt] = m
    ms = list(results.values())
    if a.save:
        m, en = ms[0], ms[0].energies()
        np.savez(a.save, x=m.state.x, v=m.state.v, w=m.state.w, pairs=m.pairs, xi=m.pair_xi,
                 mk=m.pair_mk, fd=m.fd, td=m.td, force=m.bonds.force,
                 energies=np.array([en[k] for k in sorted(en)]))  # fmt: skip
    for m in ms[1:]:
        same = all(
            np.array_equal(getattr(ms[0].state, k), getattr(m.state, k)) for k in ("x", "v", "w")
        )
        same &= np.array_equal(ms[0].pair_xi, m.pair_xi) and np.array_equal(ms[0].fd, m.fd)
        same &= ms[0].energies() == m.energies()
        print("bit-identical to the first thread count:", same)


if __name__ == "__main__":
    main()
