"""The El Aljibe bench blast end to end (published-cases.md §1, issue 5).

Default run: the quick preset, checked against bands that follow from the physics of a
quarry bench blast (face velocities of metres to tens of m/s, a response over tens of
milliseconds) and for particles leaving through the non-reflecting edges. The accuracy
targets against the high-speed-video measurements run at the default resolution under
``-m validation``.
"""

from pathlib import Path

import numpy as np
import pytest

from rockblast.blast import run_blast
from rockblast.design import load_design
from rockblast.io.hdf5 import list_snapshots, read_snapshot
from rockblast.report.references import EL_ALJIBE as REF

ROOT = Path(__file__).resolve().parents[1]
DESIGN = ROOT / "examples" / "el_aljibe.toml"


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("el_aljibe_quick")
    design = load_design(DESIGN)
    return design, run_blast(design, preset="quick", output=out), out


# The default (100 mm) resolution's face, docs/validation.md (like for like: the face
# through the measured burdens, 0.4 m clusters, rock above the charge): v0 (m/s) and t99
# (ms) at 9.72 / 7.56 / 6.52 / 4.97 / 3.02 m. Across 75-200 mm the velocities spread by at
# most 6 % and the response times by 9 % (resolution study), so the quick preset must come
# within RESOLUTION_SPREAD of them (the quick row itself: -2.2 to +0.3 % in v0, -8.0 to
# +8.6 % in t99). This is a convergence check against the project's own finer run.
DEFAULT_V0 = (22.73, 20.41, 18.92, 16.57, 13.48)
DEFAULT_T99 = (19.8, 18.8, 18.5, 19.1, 18.3)
RESOLUTION_SPREAD = 0.10


def test_quick_face_response_near_the_converged_face(quick):
    _, summary, _ = quick
    face = summary["face"]
    assert [r["name"] for r in face] == [f"fragment_{k}" for k in range(1, 6)]
    for r, v0, t99 in zip(face, DEFAULT_V0, DEFAULT_T99, strict=True):
        assert r["velocity_m_s"] == pytest.approx(v0, rel=RESOLUTION_SPREAD), r
        assert r["response_time_ms"] == pytest.approx(t99, rel=RESOLUTION_SPREAD), r
        assert r["first_motion_ms"] < r["response_time_ms"]
    # less burden, faster face: the burden shrinks from the toe to the crest (2.47 m at
    # 9.72 m against 4.10 m at 3.02 m), so the velocity rises with height
    v = [r["velocity_m_s"] for r in face]
    assert all(a > b for a, b in zip(v, v[1:], strict=False)), v


def test_quick_no_particle_escapes_through_the_absorbing_edges(quick):
    design, _, out = quick
    (lo, hi) = design.domain_box()
    snaps = list_snapshots(out / "snapshots.h5")
    last = read_snapshot(out / "snapshots.h5", len(snaps) - 1)
    x = np.asarray(last["x"])
    spacing = design.at_resolution("quick").resolution.spacing
    # back (x_min) and bottom (y_min) are non-reflecting: nothing may pass them
    assert x[:, 0].min() > lo[0] - spacing
    assert x[:, 1].min() > lo[1] - spacing


def test_quick_writes_the_run_folder(quick):
    _, summary, out = quick
    for name in ("summary.json", "manifest.json", "report.md", "snapshots.h5", "snapshots.xdmf"):
        assert (out / name).is_file(), name
    assert set(summary["flyrock"]) >= {"max_distance_m", "max_speed_m_s"}
    # the quick throw is 38.6 m (docs/validation.md); it is not converged (30.3 m at 75 mm),
    # so the band is the resolution study's 30.3-38.6 m widened by 25 %
    assert 0.75 * 30.3 < summary["throw_m"] < 1.25 * 38.6


@pytest.mark.validation
def test_default_resolution_meets_the_accuracy_targets(tmp_path):
    """The project's targets at the default resolution: MAPE of face velocity ≤ 10 % and of
    response time ≤ 8 % against the test (the paper's LS-DYNA model: 10.4 % and 8.4 %); a
    velocity profile peaking inside the face. Not met today (docs/validation.md)."""
    summary = run_blast(load_design(DESIGN), output=tmp_path)
    v = np.array([r["velocity_m_s"] for r in summary["face"]])
    t = np.array([r["response_time_ms"] for r in summary["face"]])
    v_err = np.mean(np.abs(v - np.array(REF.velocity_test_m_s)) / np.array(REF.velocity_test_m_s))
    t_err = np.mean(np.abs(t - np.array(REF.response_test_ms)) / np.array(REF.response_test_ms))
    assert v_err <= 0.10 and t_err <= 0.08, (v_err, t_err)
    assert np.all((t >= 20.0) & (t <= 28.0))
    assert int(np.argmax(v)) not in (0, len(v) - 1), v  # peak inside the face


def test_quick_face_profiles_start_on_the_design_face_and_move_out(quick):
    design, summary, out = quick
    prof = summary["face_profiles"]
    z = np.array(prof["height_m"])
    front = np.array([[np.nan if v is None else v for v in row] for row in prof["front_m"]])
    spacing = design.at_resolution("quick").resolution.spacing
    # the face polyline from the toe (0, 0) to the crest, interpolated by hand: the
    # outermost particle of a bin lies on the face at the bin's lowest height, within a
    # spacing
    face = np.asarray(design.bench.face, float)
    z_lo = z - 0.5 * (z[1] - z[0])
    x_face = np.interp(z_lo, face[:, 1], face[:, 0])
    ok = np.isfinite(front[0])
    assert ok.sum() >= 0.8 * z.size
    np.testing.assert_allclose(front[0][ok], x_face[ok], atol=1.5 * spacing)
    assert prof["time_ms"][0] == 0.0 and prof["time_ms"][-1] == pytest.approx(
        summary["handoff_time_s"] * 1e3
    )
    moved = front[-1] - front[0]
    assert np.nanmedian(moved) > 0.2  # the face has gone out (15-20 m/s over tens of ms)
    assert (out / "face_profiles.png").is_file()
