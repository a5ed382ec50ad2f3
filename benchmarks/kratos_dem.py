"""Kratos Multiphysics peer of benchmarks/dem_contacts.py: the same disc packing in Kratos'
DEMApplication (2D: ``CylinderParticle2D``, ``DEM_D_Linear_viscous_Coulomb2D``), a fixed
step, run in an interpreter that has Kratos.

    pip install KratosMultiphysics KratosDEMApplication
    python benchmarks/kratos_dem.py PACKING.npz STEPS THREADS [SEARCH_EVERY [TOLERANCE]]

PACKING.npz is written by dem_contacts.py (x, r, box width, density, k_n, e, μ, dt, g).
How the parameters are matched (docstring of :func:`kratos_material`):

- Kratos' 2D linear law sets k_n = (π/4) E* per metre of thickness, with
  E* = E/(2(1 − ν²)) for two equal materials (and for a disc on a wall of the same
  material), so E = 8 (1 − ν²) k_n / π gives rockblast's k_n;
  its tangential stiffness is k_t = k_n (1 − ν)/(1 − ν/2) (6/7 k_n at ν = 0.25), which
  dem_contacts.py gives rockblast as ``kt_ratio``;
- both codes use the viscous normal dashpot c_n = 2γ √(m* k_n) (and c_t = 2γ √(m* k_t));
  rockblast derives γ from e by the contact that ends at δ = 0 (Luding 2008), Kratos by
  the one that ends when the force is zero (Schwager & Pöschel 2007, "Coefficient of
  restitution and linear–dashpot model revisited", Granular Matter 9:465–469), so Kratos
  is given the restitution that its formula maps to rockblast's γ (:func:`kratos_restitution`);
- friction: STATIC = DYNAMIC = μ; no rolling friction; no global damping.

Kratos integrates translations with symplectic Euler (v += a dt, x += v dt: the same
positions as velocity Verlet) and clips the total normal force at zero, which rockblast
does not. Prints one JSON line: wall time of the stepping loop, contacts (counted from
the positions by :func:`count_contacts`, the same function for both codes), kinetic
energy and mean overlap at the end, peak memory.
"""

from __future__ import annotations

import json
import math
import os
import resource
import sys
import tempfile
import time

import numpy as np

NU = 0.25  # Kratos' Poisson ratio: sets only k_t/k_n (module docstring)


def _peak_rss_mb() -> float:
    """This process's peak resident memory (MiB): VmHWM, not getrusage's ru_maxrss, which
    a child keeps from the parent it was forked from across exec (Linux)."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def count_contacts(x, r):
    """(number of overlapping pairs, mean overlap δ/⟨r⟩ over them) from positions ``x``
    (n, 2) and radii ``r``, by a cell grid of twice the largest radius (NumPy only, so the
    same count serves both codes)."""
    x, r = np.asarray(x, float), np.asarray(r, float)
    cell = 2.0 * r.max()
    c = np.floor((x - x.min(axis=0)) / cell).astype(np.int64) + 1
    ny = int(c[:, 1].max()) + 2
    key = c[:, 0] * ny + c[:, 1]
    order = np.argsort(key, kind="stable")
    sk = key[order]
    delta = []
    for off in (0, ny - 1, ny, ny + 1, 1):  # each neighbouring cell pair once
        lo = np.searchsorted(sk, sk + off, "left")
        hi = np.searchsorted(sk, sk + off, "right")
        cnt = hi - lo
        a = np.repeat(np.arange(sk.size), cnt)
        b = np.repeat(lo - np.cumsum(cnt) + cnt, cnt) + np.arange(cnt.sum())
        if off == 0:
            keep = b > a
            a, b = a[keep], b[keep]
        i, j = order[a], order[b]
        d = r[i] + r[j] - np.hypot(*(x[i] - x[j]).T)
        delta.append(d[d > 0])
    d = np.concatenate(delta)
    return int(d.size), float(d.mean() / r.mean()) if d.size else 0.0


def kratos_restitution(e: float) -> float:
    """The restitution Kratos' linear law maps to rockblast's dashpot ratio
    γ = −ln e/√(π² + ln² e): Kratos' e(γ) for γ < 1/√2 (Schwager & Pöschel 2007)."""
    le = math.log(e)
    g = -le / math.sqrt(math.pi**2 + le * le)
    s = math.sqrt(1.0 - g * g)
    return math.exp(-g / s * (math.pi - math.atan(2.0 * g * s / (1.0 - 2.0 * g * g))))


def kratos_material(rho, kn, e, mu) -> dict:
    """MaterialsDEM.json: E = 8(1 − ν²) k_n/π (module docstring)."""
    young = 8.0 * (1.0 - NU**2) * kn / math.pi
    return {
        "materials": [
            {
                "material_name": "rock",
                "material_id": 1,
                "Variables": {
                    "PARTICLE_DENSITY": rho,
                    "YOUNG_MODULUS": young,
                    "POISSON_RATIO": NU,
                    "PARTICLE_SPHERICITY": 1.0,
                },
            }
        ],
        "material_relations": [
            {
                "material_names_list": ["rock", "rock"],
                "material_ids_list": [1, 1],
                "Variables": {
                    "DEM_DISCONTINUUM_CONSTITUTIVE_LAW_NAME": "DEM_D_Linear_viscous_Coulomb2D",
                    "STATIC_FRICTION": mu,
                    "DYNAMIC_FRICTION": mu,
                    "FRICTION_DECAY": 500.0,
                    "COEFFICIENT_OF_RESTITUTION": kratos_restitution(e),
                    "ROLLING_FRICTION": 0.0,
                    "ROLLING_FRICTION_WITH_WALLS": 0.0,
                    "DEM_ROLLING_FRICTION_MODEL_NAME": "DEMRollingFrictionModelConstantTorque",
                },
            }
        ],
        "material_assignation_table": [
            ["SpheresPart.DEMParts_Discs", "rock"],
            ["RigidFacePart.DEM-FEM-Wall2D_Box", "rock"],
        ],
    }


def write_packing(path: str, x, r) -> None:
    """``<name>DEM.mdpa``: one CylinderParticle2D per disc, radii as nodal data; the
    numbers are written with repr, so they read back bit for bit (:func:`read_packing`)."""
    n = len(r)
    with open(path, "w") as f:
        f.write("Begin ModelPartData\nEnd ModelPartData\n\nBegin Properties 0\nEnd Properties\n\n")
        f.write("Begin Nodes\n")
        f.writelines(f"{k + 1} {float(x[k, 0])!r} {float(x[k, 1])!r} 0.0\n" for k in range(n))
        f.write("End Nodes\n\nBegin Elements CylinderParticle2D\n")
        f.writelines(f"{k + 1} 0 {k + 1}\n" for k in range(n))
        f.write("End Elements\n\nBegin NodalData RADIUS\n")
        f.writelines(f"{k + 1} 0 {float(r[k])!r}\n" for k in range(n))
        f.write("End NodalData\n\nBegin SubModelPart DEMParts_Discs\n Begin SubModelPartNodes\n")
        f.writelines(f"{k + 1}\n" for k in range(n))
        f.write(" End SubModelPartNodes\n Begin SubModelPartElements\n")
        f.writelines(f"{k + 1}\n" for k in range(n))
        f.write(" End SubModelPartElements\nEnd SubModelPart\n")


def read_packing(path: str):
    """Positions (n, 2) and radii of a file written by :func:`write_packing`."""
    nodes, radius, block = {}, {}, None
    with open(path) as f:
        for line in f:
            w = line.split()
            if not w:
                continue
            if w[0] == "Begin":
                block = w[1] + (w[2] if len(w) > 2 else "")
            elif w[0] == "End":
                block = None
            elif block == "Nodes":
                nodes[int(w[0])] = (float(w[1]), float(w[2]))
            elif block == "NodalDataRADIUS":
                radius[int(w[0])] = float(w[2])
    ids = sorted(nodes)
    return np.array([nodes[k] for k in ids]), np.array([radius[k] for k in ids])


def write_box(path: str, width: float, height: float) -> None:
    """``<name>DEM_FEM_boundary.mdpa``: the box's left, bottom and right walls (fixed)."""
    pts = [(0.0, height), (0.0, 0.0), (width, 0.0), (width, height)]
    with open(path, "w") as f:
        f.write("Begin ModelPartData\nEnd ModelPartData\n\nBegin Properties 0\nEnd Properties\n\n")
        f.write("Begin Nodes\n")
        f.writelines(f"{k + 1} {float(p[0])!r} {float(p[1])!r} 0.0\n" for k, p in enumerate(pts))
        f.write("End Nodes\n\nBegin Conditions RigidEdge2D2N\n1 0 1 2\n2 0 2 3\n3 0 3 4\n")
        f.write("End Conditions\n\nBegin SubModelPart DEM-FEM-Wall2D_Box\n")
        f.write(" Begin SubModelPartData\n  LINEAR_VELOCITY [3] (0.0, 0.0, 0.0)\n")
        f.write("  ANGULAR_VELOCITY [3] (0.0, 0.0, 0.0)\n  RIGID_BODY_MOTION 0\n")
        f.write("  FIXED_MESH_OPTION 0\n  FREE_BODY_MOTION 0\n  IS_GHOST 0\n")
        f.write("  IDENTIFIER Box\n  FORCE_INTEGRATION_GROUP 0\n End SubModelPartData\n")
        f.write(" Begin SubModelPartNodes\n1\n2\n3\n4\n End SubModelPartNodes\n")
        f.write(" Begin SubModelPartConditions\n1\n2\n3\n End SubModelPartConditions\n")
        f.write("End SubModelPart\n")


def project(name, dt, steps, g, search_every, tolerance) -> dict:
    return {
        "problem_name": name,
        "Dimension": 2,
        "ElementType": "CylinderPartDEMElement2D",
        "do_print_results_option": False,
        "dem_inlet_option": False,
        "FinalTime": dt * (steps + 10),
        "MaxTimeStep": dt,
        "GravityX": g[0],
        "GravityY": g[1],
        "GravityZ": 0.0,
        "GlobalDamping": 0.0,
        "RotationOption": True,
        "RollingFrictionOption": False,
        "TranslationalIntegrationScheme": "Symplectic_Euler",
        "RotationalIntegrationScheme": "Direct_Integration",
        "NeighbourSearchFrequency": search_every,
        "SearchTolerance": tolerance,
        "search_tolerance_against_walls": tolerance,
        "OutputTimeStep": 1e9,
        "GraphExportFreq": 1e9,
        "VelTrapGraphExportFreq": 1e9,
        "solver_settings": {
            "strategy": "sphere_strategy",
            "RemoveBallsInitiallyTouchingWalls": False,
            "material_import_settings": {"materials_filename": "MaterialsDEM.json"},
        },
    }


def _state(part):
    import KratosMultiphysics as KM

    nodes = sorted(part.Nodes, key=lambda n: n.Id)
    x = np.array([(n.X, n.Y) for n in nodes])
    r = np.array([n.GetSolutionStepValue(KM.RADIUS) for n in nodes])
    m = np.array([n.GetSolutionStepValue(KM.NODAL_MASS) for n in nodes])
    v = np.array([tuple(n.GetSolutionStepValue(KM.VELOCITY))[:2] for n in nodes])
    w = np.array([n.GetSolutionStepValue(KM.ANGULAR_VELOCITY)[2] for n in nodes])
    kin = 0.5 * np.sum(m * np.sum(v**2, axis=1)) + 0.5 * np.sum(0.5 * m * r**2 * w**2)
    return x, r, m, float(kin)


def main(packing, steps=100, threads=2, search_every=1, tolerance=0.0, samples=5) -> dict:
    os.environ["OMP_NUM_THREADS"] = str(threads)
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")  # see dem_contacts.py
    p = np.load(packing)
    import KratosMultiphysics as KM
    from KratosMultiphysics.DEMApplication.DEM_analysis_stage import DEMAnalysisStage

    KM.Logger.GetDefaultOutput().SetSeverity(KM.Logger.Severity.WARNING)
    floor = _peak_rss_mb()
    tmp = tempfile.mkdtemp()
    name = "pack"
    x0, r0 = p["x"], p["r"]
    write_packing(os.path.join(tmp, name + "DEM.mdpa"), x0, r0)
    write_box(
        os.path.join(tmp, name + "DEM_FEM_boundary.mdpa"), float(p["width"]), 10 * x0[:, 1].max()
    )
    with open(os.path.join(tmp, "MaterialsDEM.json"), "w") as f:
        json.dump(kratos_material(*(float(p[k]) for k in ("rho", "kn", "e", "mu"))), f)
    dt = float(p["dt"])
    prm = project(name, dt, steps, p["g"].tolist(), search_every, tolerance)
    cwd = os.getcwd()
    os.chdir(tmp)  # a DEMAnalysisStage reads its files from the working directory
    try:
        t0 = time.perf_counter()
        sim = DEMAnalysisStage(KM.Model(), KM.Parameters(json.dumps(prm)))
        sim.Initialize()
        t_setup = time.perf_counter() - t0
        part = sim.spheres_model_part
        x, r, m, _ = _state(part)
        if not (np.array_equal(r, r0) and np.allclose(x, x0, rtol=0, atol=1e-12)):
            raise RuntimeError(f"Kratos read another packing: {np.abs(x - x0).max()}, "
                               f"{np.abs(r - r0).max()}, {len(r)} of {len(r0)}")  # fmt: skip
        counts, wall, done = [count_contacts(x, r)[0]], 0.0, 0
        chunk = [steps // samples + (k < steps % samples) for k in range(samples)]
        for c in chunk:
            t1 = time.perf_counter()
            for _ in range(c):
                sim.time = sim._AdvanceTime()
                sim.InitializeSolutionStep()
                sim._GetSolver().SolveSolutionStep()
                sim.FinalizeSolutionStep()
            wall += time.perf_counter() - t1
            done += c
            x, r, m, kin = _state(part)
            counts.append(count_contacts(x, r)[0])
        n_end, overlap = count_contacts(x, r)
    finally:
        os.chdir(cwd)
    peak = _peak_rss_mb()
    n = len(r)
    contacts = float(np.mean(counts))
    return {
        "code": "kratos",
        "particles": n,
        "steps": done,
        "threads": threads,
        "search_every": search_every,
        "search_tolerance": tolerance,
        "wall_s": wall,
        "contacts_mean": contacts,
        "contacts_start_end": [counts[0], counts[-1]],
        "contact_updates_per_s": contacts * done / wall,
        "particle_updates_per_s": n * done / wall,
        "kinetic_end": kin,
        "mean_overlap_end": overlap,
        "mass_check": float(np.max(np.abs(m / (float(p["rho"]) * np.pi * r**2) - 1.0))),
        "setup_s": t_setup,
        "runtime_floor_mb": floor,
        "peak_rss_mb": peak,
        "bytes_per_particle_above_floor": (peak - floor) * 2**20 / n,
    }


if __name__ == "__main__":
    a = sys.argv[1:]
    kw = dict(steps=int(a[1]), threads=int(a[2]))
    if len(a) > 3:
        kw["search_every"] = int(a[3])
    if len(a) > 4:
        kw["tolerance"] = float(a[4])
    print(json.dumps(main(a[0], **kw)))
