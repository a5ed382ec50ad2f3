"""A face cluster's computed path read as the video was: fitted with the field trajectory method.

Bermejo et al. (published-cases.md §1) measured each face "fragment" on high-speed video and
fitted its track with the point trajectory model with drag (docs/ballistics.md,
:func:`rockblast.ballistics.fit_track`):

    z'' = −(k/2) z' √(z'² + y'²),   y'' = −g − (k/2) y' √(z'² + y'²),   k = ρ_air C_D S/m,

adjusting the launch velocity (vz0, vy0) from the first tracked point until the model path
best fits the whole track (least squares). Here the track is the cluster's centre of mass
(the face monitor's mass-weighted mean position, ``x_x_m``/``x_y_m`` columns) over the part
of the SPH record the video would see:

ASSUMED window: from the displacement-onset time (the centre has moved
:data:`rockblast.analysis.face.ONSET_DISPLACEMENT` = 10 mm, the video's first visible motion)
to the end of the SPH record; the first tracked point is the first sample at or after the
onset, and the track is read from there every video frame (2400 fps, linear interpolation
between the monitor's samples). The video followed the fragments for longer (10–30 points
~0.05 s apart), after the face had stopped accelerating; the SPH record ends at 60 ms while
the face is still accelerating, so the fitted speed is a weighted mean of a speed still
rising, not a launch speed after the push ended. Set beside the plateau v0 it says how much
the two ways of reading a velocity differ on the same computed motion.

With k = 0 the model is linear in (vz0, vy0) and the fit has the closed form
vz0 = Σ τᵢ(zᵢ − z₀)/Σ τᵢ², vy0 = Σ τᵢ(yᵢ − y₀ + ½gτᵢ²)/Σ τᵢ² (τᵢ = tᵢ − t₀): the speed the
fit gives a track is its least-squares straight-line speed once gravity is taken out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rockblast.analysis.face import ONSET_DISPLACEMENT, displacement_onset_time
from rockblast.ballistics import drag_factor, fit_track, sphere
from rockblast.ballistics.fitting import G
from rockblast.errors import InputError

#: Drag coefficient of a rock fragment, as the hand-off flight uses (analysis.handoff).
CLUSTER_CD = 0.8
#: Fewest tracked points a fit is made from (the video's tracks had 10–30).
MIN_POINTS = 10
#: Frame interval of the high-speed video (2400 fps, published-cases.md §1): the track is read
#: at these instants from the window's start, as the camera would have sampled it.
VIDEO_FRAME_S = 1.0 / 2400.0


@dataclass(frozen=True)
class ClusterFit:
    """Launch speed (m/s) and angle above the horizontal (deg, towards +x positive) fitted to
    a cluster's track from ``t_start`` to ``t_end`` (s, ``points`` frames), their standard
    uncertainties, the drag factor held fixed (1/m) and the rms residual of the fit (m)."""

    speed: float
    angle_deg: float
    sigma_speed: float
    sigma_angle_deg: float
    t_start: float
    t_end: float
    points: int
    drag_factor: float
    rms_residual: float


def cluster_drag_factor(diameter, density, cd=CLUSTER_CD, air_density=1.2) -> float:
    """k = ρ_air C_D S/m (1/m) of a sphere of the cluster's diameter and the rock's density
    (ASSUMED shape: the 2D cluster stands for a block of its own size)."""
    if not (np.isfinite(diameter) and diameter > 0 and np.isfinite(density) and density > 0):
        raise InputError("cluster", (diameter, density), "diameter and density must be > 0")
    m, s = sphere(diameter, density)
    return float(drag_factor(m, s, cd, air_density))


def video_window(t, x, threshold=ONSET_DISPLACEMENT) -> slice:
    """Samples the video would see (ASSUMED rule, module docstring): from the first sample
    at or after the displacement onset of the centre ``x`` (n, dim) to the end of the record.
    An empty slice when the centre never moves ``threshold``."""
    t = np.asarray(t, float)
    onset = displacement_onset_time(t, x, threshold)
    if not np.isfinite(onset):
        return slice(t.size, t.size)
    return slice(int(np.searchsorted(t, onset - 1e-12 * max(1.0, abs(onset)))), t.size)


def fit_cluster_track(
    t,
    x,
    *,
    drag=0.0,
    threshold=ONSET_DISPLACEMENT,
    frame=VIDEO_FRAME_S,
    min_points=MIN_POINTS,
    g=G,
) -> ClusterFit:
    """Fit the video window of a cluster's centre track (t (n,), x (n, 2): horizontal, up),
    read every ``frame`` seconds from the window's first sample (None: every sample), with
    :func:`rockblast.ballistics.fit_track`, launch at the window's first point, drag factor
    ``drag`` (1/m) held fixed. InputError ``track`` when the window holds fewer than
    ``min_points`` frames (the cluster barely moved in the record)."""
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    if x.ndim != 2 or x.shape[0] != t.size or x.shape[1] != 2:
        raise InputError("track", x.shape, f"need positions (n, 2) for n = {t.size} times")
    w = video_window(t, x, threshold)
    tw, xw = t[w], x[w]
    if frame is not None and tw.size:
        if not (np.isfinite(frame) and frame > 0):
            raise InputError("frame", frame, "the video frame interval must be > 0 s")
        tf = tw[0] + frame * np.arange(int(np.floor((tw[-1] - tw[0]) / frame + 1e-9)) + 1)
        tw, xw = tf, np.column_stack([np.interp(tf, tw, xw[:, j]) for j in range(2)])
    n = tw.size
    if n < min_points:
        raise InputError(
            "track",
            n,
            f"only {n} frames after the {threshold * 1e3:g} mm displacement onset; "
            f"need {min_points}",
        )
    f = fit_track(tw, xw[:, 0], xw[:, 1], drag_factor=float(drag), g=g)
    return ClusterFit(
        speed=f.speed,
        angle_deg=f.angle_deg,
        sigma_speed=f.sigma["speed"],
        sigma_angle_deg=f.sigma["angle_deg"],
        t_start=float(tw[0]),
        t_end=float(tw[-1]),
        points=int(n),
        drag_factor=float(drag),
        rms_residual=f.rms_residual,
    )
