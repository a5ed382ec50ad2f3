"""The DEM benchmark's helpers (benchmarks/kratos_dem.py): the packing file written for
Kratos reads back bit for bit, and the contact count both codes are measured with agrees
with a brute-force count over all pairs."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np

_path = Path(__file__).resolve().parents[1] / "benchmarks" / "kratos_dem.py"
_spec = importlib.util.spec_from_file_location("kratos_dem", _path)
kd = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(kd)


def _discs(n=400, seed=3):
    rng = np.random.default_rng(seed)
    r = rng.uniform(0.01, 0.015, n)
    x = rng.uniform(0.0, 0.5, (n, 2)) * [1.0, 0.7] + [-0.1, 2.3]
    return x, r


def test_packing_file_round_trips_exactly(tmp_path):
    x, r = _discs()
    x[0] = [1.0 / 3.0, -2.0e-17]  # digits a short format would lose
    path = tmp_path / "packDEM.mdpa"
    kd.write_packing(str(path), x, r)
    x2, r2 = kd.read_packing(str(path))
    assert np.array_equal(x2, x) and np.array_equal(r2, r)


def test_contact_count_matches_all_pairs():
    x, r = _discs()
    i, j = np.triu_indices(len(r), 1)
    d = r[i] + r[j] - np.hypot(*(x[i] - x[j]).T)
    n, mean = kd.count_contacts(x, r)
    assert n == int(np.sum(d > 0)) > 50
    assert np.isclose(mean, d[d > 0].mean() / r.mean(), rtol=1e-12)
