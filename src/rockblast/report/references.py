"""Published outcomes that a run is compared with, kept as data in one place.

Numbers are copied from the papers (docs/published-cases.md); each table names its source
paper. The accuracy targets are the project's, not the paper's.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Targets:
    """Accuracy targets for the face response: mean absolute percentage errors (%) of the
    face velocity and response time against the test, a band for the response time (ms)
    and whether velocity versus height must be convex (bulging, largest inside the face)."""

    velocity_mape_percent: float
    response_mape_percent: float
    response_band_ms: tuple[float, float]
    convex: bool = True
    source: str = ""


@dataclass(frozen=True)
class FaceReference:
    """Measured ("test") and published-model face response of one case, one row per face
    fragment; ``map_times_s``: times of the paper's velocity maps."""

    case: str
    source: str
    model_label: str
    bench_height_m: float
    height_m: tuple[float, ...]
    burden_m: tuple[float, ...]
    velocity_test_m_s: tuple[float, ...]
    velocity_model_m_s: tuple[float, ...]
    response_test_ms: tuple[float, ...]
    response_model_ms: tuple[float, ...]
    map_times_s: tuple[float, ...] = ()
    targets: Targets | None = None
    labels: tuple[str, ...] = field(default=())

    def rows(self) -> int:
        return len(self.height_m)


#: El Aljibe quarry bench blast, published-cases.md §1 (field measurement by high-speed video at
#: 2400 fps and the paper's LS-DYNA 2D plane-strain SPH model).
EL_ALJIBE = FaceReference(
    case="el_aljibe",
    source=(
        'Bermejo, Navarro, Sanchidrián, Segarra & Castedo, "SPH modelling of rock '
        'blasting: calibration from bench face movement data" (UPM; EU project SLIM); '
        "docs/published-cases.md §1"
    ),
    model_label="paper's LS-DYNA model",
    bench_height_m=11.6,
    height_m=(9.72, 7.56, 6.52, 4.97, 3.02),
    burden_m=(2.47, 3.30, 3.40, 3.83, 4.10),
    velocity_test_m_s=(14.03, 18.24, 18.61, 17.14, 16.51),
    velocity_model_m_s=(17.50, 18.22, 22.00, 17.90, 17.23),
    response_test_ms=(23.1, 23.6, 23.8, 24.1, 24.5),
    response_model_ms=(20.7, 20.9, 23.1, 23.1, 21.3),
    map_times_s=(0.030, 0.060),
    targets=Targets(
        velocity_mape_percent=10.0,
        response_mape_percent=8.0,
        response_band_ms=(20.0, 28.0),
        convex=True,
        source="rockblast's targets for this case (about the paper's own model's errors)",
    ),
    labels=("1", "2", "3", "4", "5"),
)

REFERENCES = {EL_ALJIBE.case: EL_ALJIBE}


def references_for(name: str | None) -> FaceReference | None:
    """The reference table of a case by its design name (None if there is none)."""
    return REFERENCES.get(str(name)) if name else None
