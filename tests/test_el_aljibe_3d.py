"""examples/el_aljibe_3d.toml: the El Aljibe bench as a 3D slice of its row (issue 12).

The slice runs from the hole's plane (a mirror holding half the hole) to the mid-spacing
plane (a mirror). Checked here at the quick resolution: the clusters carry the measured
burdens in front of the hole and their 3D distances midway between holes; the slice holds
half the real charge's energy; and a short run end to end, whose face first moves when the
P-wave from the detonating column can reach it and whose books close. The comparison with
the test at 400 and 300 mm is in docs/validation.md.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from rockblast.assembly import build_case
from rockblast.blast import run_blast
from rockblast.design import load_design
from rockblast.design.derived import point_burden
from rockblast.materials.library import get_material

ROOT = Path(__file__).resolve().parents[1]
DESIGN = ROOT / "examples" / "el_aljibe_3d.toml"
HEIGHTS = (9.72, 7.56, 6.52, 4.97, 3.02)
BURDENS = (2.47, 3.30, 3.40, 3.83, 4.10)  # published-cases.md §1


@pytest.fixture(scope="module")
def design():
    return load_design(DESIGN)


@pytest.fixture(scope="module")
def case(design):
    return build_case(design, "quick", loading="borehole_pressure")


def test_clusters_carry_the_measured_burdens_in_front_of_and_between_the_holes(design, case):
    s = design.at_resolution("quick").resolution.spacing
    half = 0.5 * design.bench.spacing
    for k, b in enumerate(BURDENS):
        for name, expect in (
            (f"fragment_{k + 1}", b),
            (f"fragment_{k + 1}_mid", math.hypot(b, half)),
        ):
            ms = case.monitors[name]
            burdens = [point_burden(design, p) for p in case.state.x[ms.ids]]
            assert abs(max(burdens) - expect) <= s, (name, burdens)


def test_the_slice_holds_half_the_real_charge(design, case):
    hole = design.holes[0]
    charge = next(seg for seg in hole.segments() if seg.kind == "explosive")
    mat = get_material(charge.material, tuple(design.materials.library))
    real = mat.density * math.pi * hole.diameter**2 / 4 * charge.length  # 76.2 kg
    load = case.loads[0]
    held = load.factor[0] * load.charge_volume[0] * mat.density  # kg of the real explosive
    assert held == pytest.approx(0.5 * real, rel=1e-9)
    assert case.wall.section_ratio[0] > 1.0  # 400 mm cells round an 89 mm hole: widened


@pytest.fixture(scope="module")
def short_run(design, tmp_path_factory):
    out = tmp_path_factory.mktemp("el_aljibe_3d")
    summary = run_blast(design, preset="quick", output=out, end_time=2.5e-3)
    return summary, out


def _ray_time(design, point) -> float:
    """Earliest arrival of the P-wave at ``point`` from the column detonating upward from
    its bottom primer at the VOD: min over the charge of t_det(u) + |x − p(u)|/c_p."""
    hole = design.holes[0]
    charge = next(seg for seg in hole.segments() if seg.kind == "explosive")
    lib = tuple(design.materials.library)
    vod = get_material(charge.material, lib).burn.D
    rock = get_material(design.rock.material, lib)
    u = np.linspace(charge.top_depth, charge.bottom_depth, 4001)
    pts = hole.point_at(u)
    t_det = (charge.bottom_depth - u) / vod
    return float(np.min(t_det + np.linalg.norm(pts - point, axis=1) / _p_wave_speed(rock)))


def _p_wave_speed(rock) -> float:
    """c_p = √((K + 4G/3)/ρ) of the RHT rock (K = A1 of its p–α/polynomial EOS)."""
    return math.sqrt((rock.eos.A1 + 4.0 * rock.strength.shear_modulus / 3.0) / rock.density)


def test_the_face_moves_when_the_p_wave_can_reach_it(design, short_run):
    """The four lower clusters in front of the hole (the top one, above the charge, sees
    only a weak first arrival) start to move out (0.05 m/s) no earlier than the ray from
    the detonating column less a kernel support's travel, 2h/c_p (SPH's precursor), and
    no later than six smoothing lengths' travel after it (the front's rise is smeared over
    a few h at 400 mm; measured lags 0.13-0.33 ms)."""
    _, out = short_run
    rock = get_material(design.rock.material, tuple(design.materials.library))
    h = 1.3 * design.at_resolution("quick").resolution.spacing
    tau = h / _p_wave_speed(rock)
    for k in range(2, 6):
        a = np.genfromtxt(out / "monitors" / f"fragment_{k}.csv", delimiter=",", names=True)
        x0 = np.array([a["x_x_m"][0], a["x_y_m"][0], a["x_z_m"][0]])
        moving = np.nonzero(a["v_x_m_s"] > 0.05)[0]
        assert moving.size, k
        t = a["time_s"][moving[0]]
        ray = _ray_time(design, x0)
        assert ray - 2.0 * tau <= t <= ray + 6.0 * tau, (k, t, ray, tau)


def test_the_short_run_closes_its_books_and_writes_its_folder(design, short_run):
    summary, out = short_run
    e = np.genfromtxt(out / "energy.csv", delimiter=",", names=True)
    assert e["explosive_work_J"][-1] > 0.0
    # measured: 20 kJ of 5.0 MJ at 2.5 ms (0.40 %), 8 kJ of 56.6 MJ at 60 ms (0.014 %)
    assert abs(e["error_J"][-1]) <= 0.01 * e["input_J"][-1]
    names = {r["name"] for r in summary["face"]}
    assert names == {f"fragment_{k}{m}" for k in range(1, 6) for m in ("", "_mid")}
    for name in ("report.md", "snapshots.xdmf", "summary.json"):  # xdmf: ParaView's 3D view
        assert (out / name).is_file(), name
