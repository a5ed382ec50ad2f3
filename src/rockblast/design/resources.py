"""Memory and run time a design needs, estimated before anything is built.

``rockblast check`` prints the estimate and refuses a resolution whose particles cannot
fit this machine's memory (and ``Design.at_resolution`` and the case builder refuse it
before allocating), naming the figure, instead of a run that dies in an allocation.

The estimate is deliberately simple:

- particles N: :func:`rockblast.design.derived.particle_count_estimate` (rock area or
  volume over spacing^dim, the refinement zone at its own spacing);
- memory = ``BASE_BYTES`` + N × ``BYTES_PER_PARTICLE[dim]``. The 2D figure is measured:
  the peak resident memory of building and stepping the borehole-pressure case grows by
  720 bytes per particle between 45,600 and 198,259 particles (RHT rock, one thread); the
  particle state itself is about 500 bytes (``tests/test_reliability_inputs.py`` checks
  the constant against ``sph.state``), the neighbour lists the rest. 3D is scaled from
  the state (about 600 bytes) and about four times the neighbours;
- time steps = t_SPH / dt with dt = 0.3 h / c_p (the CFL step of the solver), h = 1.3 ×
  the finest spacing and c_p the fastest P-wave speed of the design's solid materials,
  or the detonation velocity with explicit products; at 100 mm in El Aljibe rock this
  gives 5.6 µs, as the solver does;
- run time = N × steps / (``UPDATES_PER_CORE_S`` × cores): 0.42–0.44 M particle-updates/s
  were measured on one core (2D borehole pressure, 45,600 and 198,259 particles), 0.89 M/s
  on two (README); in 3D 0.15–0.17 M/s on one core (the El Aljibe slice at 400 mm,
  24,346–28,144 particles, beside one other job), about 2.6 times fewer per particle for
  its three to four times more neighbours. The acceleration limit of the step and explicit
  products make real runs slower, so the time is a lower estimate, good to a factor of
  about 2.
"""

from __future__ import annotations

import math
import os

from rockblast.errors import InputError

BYTES_PER_PARTICLE = {2: 1000, 3: 2000}  # 2D: measured 720 B, with margin
BASE_BYTES = 0.5 * 2**30  # interpreter, NumPy, Numba and compiled kernels
UPDATES_PER_CORE_S = {2: 4.0e5, 3: 1.6e5}
CFL = 0.3
H_FACTOR = 1.3
# A run longer than this is not refused (it may be meant) but warned about.
LONG_RUN_S = 24 * 3600.0


def machine_memory_bytes() -> float | None:
    """Physical memory of this machine (None where the OS does not say)."""
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):
        return None


def cores() -> int:
    """Threads the compiled loops will use: NUMBA_NUM_THREADS, else the CPU count."""
    try:
        n = int(os.environ.get("NUMBA_NUM_THREADS", "") or 0)
    except ValueError:
        n = 0
    return max(n or os.cpu_count() or 1, 1)


def _p_wave_speed(mat) -> float:
    """c_p = √((K + 4G/3)/ρ) with K = ρ c² from the EOS at rest (0 without an EOS)."""
    eos = mat.eos
    if eos is None or not hasattr(eos, "sound_speed"):
        return 0.0
    try:
        c = float(eos.sound_speed(mat.density, 0.0))
    except (ValueError, ZeroDivisionError, FloatingPointError):
        return 0.0
    g = getattr(mat.strength, "G", None) or getattr(mat.strength, "shear_modulus", None) or 0.0
    speed2 = c * c + 4.0 / 3.0 * float(g) / mat.density
    return math.sqrt(speed2) if math.isfinite(speed2) and speed2 > 0.0 else 0.0


def fastest_wave_speed(design) -> float:
    """Largest P-wave speed of the rock and stemming materials, or the detonation velocity
    when the products are particles (explicit loading), m/s."""
    from rockblast.design.checks import material_slots
    from rockblast.materials.library import get_material

    lib = tuple(design.materials.library)
    explicit = design.resolution.loading == "explicit"
    best = 0.0
    for _, name, accepted in material_slots(design):
        if name is None:
            continue
        mat = get_material(name, lib)
        if mat.kind == "explosive":
            if explicit and mat.burn is not None:
                best = max(best, float(mat.burn.D))
            continue
        if "air" not in accepted:
            best = max(best, _p_wave_speed(mat))
    return best or 5000.0  # no solid with an EOS: a typical rock


def estimate(design, sph_time: float | None = None) -> dict:
    """Particles, memory (bytes), time step, steps and run time (s) of ``design`` at its
    resolution over ``sph_time`` (default: the run's hand-off or end time)."""
    from rockblast.design.derived import particle_count_estimate

    res = design.resolution
    n = particle_count_estimate(design)
    memory = BASE_BYTES + n * BYTES_PER_PARTICLE[design.dimension]
    finest = res.refinement.spacing if res.refinement is not None else res.spacing
    c = fastest_wave_speed(design)
    dt = CFL * H_FACTOR * finest / c
    t = sph_time if sph_time is not None else (design.run.handoff_time or design.run.end_time)
    steps = math.ceil(t / dt)
    ncore = cores()
    return {
        "particles": n,
        "memory_bytes": memory,
        "machine_memory_bytes": machine_memory_bytes(),
        "time_step_s": dt,
        "wave_speed_m_s": c,
        "steps": steps,
        "cores": ncore,
        "run_time_s": n * steps / (UPDATES_PER_CORE_S[design.dimension] * ncore),
    }


def _gib(x: float) -> str:
    return f"{x / 2**30:,.1f} GiB"


def require_fits(design, field: str = "resolution.spacing") -> dict:
    """The :func:`estimate`, or InputError naming ``field`` when its memory exceeds this
    machine's physical memory."""
    est = estimate(design)
    have = est["machine_memory_bytes"]
    if have is not None and est["memory_bytes"] > have:
        raise InputError(
            field,
            design.resolution.spacing,
            f"about {est['particles']:,} particles need about "
            f"{_gib(est['memory_bytes'])} of memory, more than this machine's "
            f"{_gib(have)}; use a coarser spacing (or a preset)",
        )
    return est


def hole_warnings(design) -> list[str]:
    """A 3D borehole-pressure design whose holes are narrower than its particles and kept
    at their own width: the products' early work then goes mostly into artificial
    viscosity (92 % in the El Aljibe slice at 400 mm; docs/validation.md)."""
    res = design.resolution
    if design.dimension != 3 or res.loading != "borehole_pressure":
        return []
    if design.bench.charge_scaling == "equivalent_cavity":
        return []
    s0 = res.refinement.spacing if res.refinement is not None else res.spacing
    narrow = [h.name or f"holes[{i}]" for i, h in enumerate(design.holes) if h.diameter < s0]
    if not narrow:
        return []
    return [
        f"{', '.join(narrow)}: the hole is narrower than the {s0 * 1e3:.0f} mm particles; "
        "at its own width most of the products' work goes into artificial viscosity: "
        "set bench.charge_scaling = 'equivalent_cavity' (docs/assembly.md) or refine "
        "round the hole"
    ]


def warnings(est: dict) -> list[str]:
    """Warnings for an estimate that fits but is long."""
    if est["run_time_s"] > LONG_RUN_S:
        return [
            f"the SPH phase needs about {est['steps']:,} steps of {est['particles']:,} "
            f"particles: about {est['run_time_s'] / 3600:,.0f} h on {est['cores']} "
            "core(s) (estimate)"
        ]
    return []
