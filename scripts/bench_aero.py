#!/usr/bin/env python3
"""Benchmark of the aerodynamic core (prints figures; not a test).

Measures, on ONE core (OMP/OPENBLAS/MKL/NUMBA_NUM_THREADS are forced to 1 below, before numpy
is imported), with ``time.perf_counter`` over repeated runs, reporting medians and [min - max]:

1. The paper's 3-D wing (``wing_lattice()``: km=40, kn=10, n_wake=80, 1200 aerodynamic
   unknowns): ``VortexLattice.assemble``, ``marcher()`` and ``steady_factor()``.
2. One full-order unsteady step of that model, ``Marcher.step`` (wake eliminated exactly).
   Target <= 100 us: the physical step dt = dx c/U = (0.1016 m / 40) / 25 m/s = 101.6 us is
   the real-time line, and the ratio to it is printed. For comparison, the naive dense step
   Gamma' = A^{-1}(T w - B Gamma) of Eq. 9 with A^{-1}B and A^{-1}T precomputed (a 1200 x 1200
   matvec).
3. A steady solve of a complete flat rectangular wing (aspect ratio 2: the right wing of span
   l = c, root on the axis, symmetric images) with km=60 x kn=50 = 3000 wing elements, lattice
   construction, assembly, LU solve and loads included. Target <= 2 s.
4. The same steady problem with AeroSandbox's ``VortexLatticeMethod`` and PteraSoftware's
   ``SteadyHorseshoeVortexLatticeMethodSolver`` (the optional ``bench`` extra,
   ``pip install -e '.[bench]'``), meshing the complete wing with the same number of panels,
   3000 (60 chordwise x 50 spanwise, uniform spacing; neither exploits symmetry, so they solve
   3000 unknowns). Printed: time ratio to our 3000-element solve, and CL, CL/alpha and the
   difference from our solve on the identical grid (60 x 25 per half wing), so the reader sees
   the same problem was solved. All run at alpha = 0.01 deg, where the linear (planar-wake)
   problem is the exact limit of the others' (PteraSoftware's trailing legs follow the
   freestream; that effect is shown once at 1 deg). A package that is missing or fails is
   reported as skipped.

Usage: .venv/bin/python scripts/bench_aero.py [--quick] [--no-external]
Runtime: about 70 s (about 25 s with --quick) on the project's 2-core machine, AeroSandbox most of it.
"""

from __future__ import annotations

import os

# One core, set before numpy (and numba) are imported so the BLAS pools start at width 1.
THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")
for _v in THREAD_VARS:
    os.environ[_v] = "1"

import argparse  # noqa: E402
import inspect  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import traceback  # noqa: E402
from collections.abc import Callable  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
import scipy  # noqa: E402
import scipy.linalg as sla  # noqa: E402

from rollwing_ros.aero import loads  # noqa: E402
from rollwing_ros.aero.lattice import Lattice  # noqa: E402
from rollwing_ros.aero.uvlm import VortexLattice  # noqa: E402
from rollwing_ros.validation.aero_cases import wing_lattice  # noqa: E402

# Wind-tunnel figures for the real-time line (paper: c = 4 in = 0.1016 m, U = 25 m/s).
CHORD_M = 0.1016
SPEED_MS = 25.0
STEP_TARGET_S = 100e-6
STEADY_TARGET_S = 2.0

# Steady comparison problem: right wing l = c from the axis, symmetric images -> AR 2 wing.
STEADY_KM, STEADY_KN = 60, 50  # ours: 3000 unknowns (the image half is free)
EXT_KN_HALF = 25  # theirs: 60 x 50 complete wing = 3000 panels = 3000 unknowns
ALPHA_DEG = 0.01
ALPHA_BIG_DEG = 1.0


# ---------------------------------------------------------------------------- helpers
def fmt_t(s: float) -> str:
    """A duration with a sensible unit."""
    if s < 1e-3:
        return f"{s * 1e6:8.1f} us"
    if s < 1.0:
        return f"{s * 1e3:8.2f} ms"
    return f"{s:8.3f} s "


def summary(ts: list[float] | np.ndarray) -> str:
    a = np.asarray(ts, float)
    return f"median {fmt_t(float(np.median(a)))}  [{fmt_t(a.min()).strip()} - {fmt_t(a.max()).strip()}]  n={a.size}"


def repeat(fn: Callable[[], Any], n: int) -> tuple[list[float], Any]:
    """Times ``fn`` n times; returns the durations and the last result."""
    ts: list[float] = []
    out: Any = None
    for _ in range(n):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return ts, out


def blas_info() -> list[str]:
    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        try:
            cfg = np.show_config(mode="dicts")
            blas = cfg["Build Dependencies"]["blas"]
            return [
                f"numpy BLAS (build config; threadpoolctl not installed): {blas.get('name')} {blas.get('version')}"
            ]
        except Exception as exc:  # pragma: no cover - very old numpy
            return [f"BLAS unknown (no threadpoolctl, {exc!r})"]
    rows = []
    for p in threadpool_info():
        rows.append(
            f"{p.get('user_api')}: {p.get('internal_api')} {p.get('version')} "
            f"({p.get('architecture', '?')}, threads={p.get('num_threads')}) "
            f"{os.path.basename(p.get('filepath', ''))}"
        )
    return rows or ["threadpoolctl found no BLAS/OpenMP pool"]


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "?"


def header(title: str) -> None:
    print(f"\n== {title}")


def cl_of(lat: Lattice, g: np.ndarray) -> float:
    dp = loads.pressure(lat, g)
    return loads.total_lift_coefficient(lat, loads.local_lift_coefficient(lat, dp))


# ---------------------------------------------------------------------------- ours
def ours_steady(km: int, kn: int, alpha: float) -> tuple[float, dict[str, float]]:
    """Complete flat rectangular wing (right half + symmetric image), CL at ``alpha`` (rad)."""
    t0 = time.perf_counter()
    lat = Lattice.wing(span=1.0, root=0.0, km=km, kn=kn, n_wake=1, images="symmetric")
    m = VortexLattice.assemble(lat)
    t1 = time.perf_counter()
    g = m.steady(m.downwash(alpha=alpha))
    t2 = time.perf_counter()
    cl = cl_of(lat, g)
    t3 = time.perf_counter()
    return cl, {"assemble": t1 - t0, "lu+solve": t2 - t1, "loads": t3 - t2}


# ---------------------------------------------------------------------------- theirs
def asb_steady(km: int, kn_half: int, alpha_deg: float) -> tuple[float, int]:
    """AeroSandbox VLM on the complete wing: span 2, chord 1, flat (NACA 0012 camber line = 0)."""
    import aerosandbox as asb

    af = asb.Airfoil("naca0012")
    wing = asb.Wing(
        symmetric=True,
        xsecs=[
            asb.WingXSec(xyz_le=[0.0, 0.0, 0.0], chord=1.0, airfoil=af),
            asb.WingXSec(xyz_le=[0.0, 1.0, 0.0], chord=1.0, airfoil=af),
        ],
    )
    plane = asb.Airplane(wings=[wing], s_ref=2.0, c_ref=1.0, b_ref=2.0)
    vlm = asb.VortexLatticeMethod(
        plane,
        asb.OperatingPoint(velocity=10.0, alpha=alpha_deg),
        spanwise_resolution=kn_half,
        chordwise_resolution=km,
        spanwise_spacing_function=np.linspace,
        chordwise_spacing_function=np.linspace,
    )
    res = vlm.run()
    return float(res["CL"]), len(vlm.vortex_strengths)


def ptera_steady(km: int, kn_half: int, alpha_deg: float) -> tuple[float, int]:
    """PteraSoftware steady horseshoe VLM on the same complete wing (symmetric, meshed whole)."""
    import pterasoftware as ps

    wcs = ps.geometry.wing_cross_section.WingCrossSection
    af = ps.geometry.airfoil.Airfoil(name="naca0012")
    wing = ps.geometry.wing.Wing(
        wing_cross_sections=[
            wcs(
                airfoil=af,
                num_spanwise_panels=kn_half,
                chord=1.0,
                spanwise_spacing="uniform",
                control_surface_symmetry_type="symmetric",
            ),
            wcs(
                airfoil=af,
                num_spanwise_panels=None,
                chord=1.0,
                Lp_Wcsp_Lpp=(0.0, 1.0, 0.0),
                control_surface_symmetry_type="symmetric",
            ),
        ],
        symmetric=True,
        symmetryNormal_G=(0.0, 1.0, 0.0),
        symmetryPoint_G_Cg=(0.0, 0.0, 0.0),
        num_chordwise_panels=km,
        chordwise_spacing="uniform",
    )
    plane = ps.geometry.airplane.Airplane(wings=[wing])
    op = ps.operating_point.OperatingPoint(vCg__E=10.0, alpha=alpha_deg)
    problem = ps.problems.SteadyProblem(airplanes=[plane], operating_point=op)
    solver = ps.steady_horseshoe_vortex_lattice_method.SteadyHorseshoeVortexLatticeMethodSolver(
        problem
    )
    if "calculate_streamlines" in inspect.signature(solver.run).parameters:
        solver.run(calculate_streamlines=False)
    else:  # 5.0.x
        solver.run()
    # Wind axes: z points down, so lift is minus the z force coefficient.
    return float(-plane.forceCoefficients_W[2]), int(solver.num_panels)


def version_of(dist: str) -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(dist)
    except PackageNotFoundError:
        return "not installed"


# ---------------------------------------------------------------------------- sections
def bench_model_build(reps: int) -> VortexLattice:
    header("1. paper 3-D wing (wing_lattice(): km=40, kn=10, n_wake=80): build and factorise")
    lat = wing_lattice()
    print(f"unknowns: {lat.n_unknowns} ({lat.n_wing} wing + {lat.kn * lat.n_wake} wake)")
    ts, model = repeat(lambda: VortexLattice.assemble(lat), reps)
    print(f"  VortexLattice.assemble   {summary(ts)}")
    ts, _ = repeat(model.marcher, reps)
    print(f"  marcher()  (LU 400x400)  {summary(ts)}")
    ts, _ = repeat(model.steady_factor, reps)
    print(f"  steady_factor() (LU)     {summary(ts)}")
    return model


def bench_step(model: VortexLattice, batches: int, per_batch: int) -> None:
    header("2. one full-order unsteady step of the 1200-unknown model")
    lat = model.lattice
    dt = (CHORD_M / lat.km) / SPEED_MS
    mar = model.marcher()
    rhs = model.downwash(alpha=1.0)
    g = np.zeros(lat.n_wing)
    h = np.zeros(lat.kn * lat.n_wake)
    for _ in range(200):  # warm caches, leave the start transient
        g, h = mar.step(g, h, rhs)
    single: list[float] = []
    batch_mean: list[float] = []
    pc = time.perf_counter
    for _ in range(batches):
        tb = pc()
        for _ in range(per_batch):
            t0 = pc()
            g, h = mar.step(g, h, rhs)
            single.append(pc() - t0)
        batch_mean.append((pc() - tb) / per_batch)
    med = float(np.median(single))
    p99 = float(np.percentile(single, 99))
    print(
        f"real-time line dt = dx c/U = ({CHORD_M} m / {lat.km}) / {SPEED_MS:g} m/s = {dt * 1e6:.1f} us;"
        f" target <= {STEP_TARGET_S * 1e6:.0f} us"
    )
    print(f"  Marcher.step (per call)  {summary(single)}  p99 {fmt_t(p99).strip()}")
    print(f"    batch means ({per_batch} steps each): {summary(batch_mean)}")
    verdict = "meets" if med <= STEP_TARGET_S else "MISSES"
    print(
        f"    median / dt = {med / dt:.2f}  (p99 / dt = {p99 / dt:.2f});"
        f" {verdict} the {STEP_TARGET_S * 1e6:.0f} us target"
    )

    # Naive dense step of Eq. 9.
    t0 = pc()
    a, b, t = model.system_matrices()
    lu = sla.lu_factor(a, check_finite=False)
    p_mat = np.ascontiguousarray(sla.lu_solve(lu, b, check_finite=False))
    r_mat = np.ascontiguousarray(sla.lu_solve(lu, t, check_finite=False))
    t_pre = pc() - t0
    w = np.array([1.0, 0.0, 0.0, 0.0])
    n = a.shape[0]

    def dense_step(gam: np.ndarray) -> np.ndarray:
        return r_mat @ w - p_mat @ gam

    # Same dynamics? 50 steps from rest against the marcher.
    gam = np.zeros(n)
    g2 = np.zeros(lat.n_wing)
    h2 = np.zeros(lat.kn * lat.n_wake)
    for _ in range(50):
        gam = dense_step(gam)
        g2, h2 = mar.step(g2, h2, rhs)
    err = float(np.max(np.abs(gam - np.concatenate([g2, h2]))) / np.max(np.abs(g2)))
    dense: list[float] = []
    for _ in range(batches):
        for _ in range(max(per_batch // 4, 50)):
            t0 = pc()
            gam = dense_step(gam)
            dense.append(pc() - t0)
    dmed = float(np.median(dense))
    print(
        f"  naive dense step A^-1(T w - B G) ({n}x{n} matvec; A^-1 B, A^-1 T precomputed in"
        f" {fmt_t(t_pre).strip()}):"
    )
    print(
        f"                           {summary(dense)}  median / dt = {dmed / dt:.2f};"
        f" {dmed / med:.1f}x Marcher.step"
    )
    print(f"    agreement with Marcher.step after 50 steps: max |diff| / max |g| = {err:.1e}")

    # The step the twin takes: the same Eq. 9 with all 1200 unknowns, keeping only the
    # projections of Gamma the loads and the wake need (FullOrderStepper, compiled).
    from rollwing_ros.aeroelastic.stepping import FullOrderStepper

    fo = FullOrderStepper(model, 0.25)
    for _ in range(200):
        fo.predict(0.1, 0.0)
        fo.commit(0.0, 0.0)
    proj: list[float] = []
    for _ in range(batches):
        tb = pc()
        for _ in range(per_batch):
            fo.predict(0.1, 0.0)
            fo.commit(0.0, 0.0)
        proj.append((pc() - tb) / per_batch)
    pmed = float(np.median(proj))
    verdict = "meets" if pmed <= STEP_TARGET_S else "MISSES"
    print(
        f"  projected full-order step (FullOrderStepper predict + commit, batch means):"
        f" {summary(proj)}; median / dt = {pmed / dt:.3f}; {verdict} the target;"
        f" {med / pmed:.0f}x faster than Marcher.step"
    )


def bench_steady(reps: int) -> tuple[list[float], float, list[float], float]:
    header(
        f"3. steady solve, complete flat rectangular wing AR 2: km={STEADY_KM} x kn={STEADY_KN}"
        f" = {STEADY_KM * STEADY_KN} elements + symmetric image, alpha = {ALPHA_DEG} deg"
    )
    a = np.radians(ALPHA_DEG)
    ours_steady(8, 4, a)  # warm-up (imports, first-call overheads)
    parts: list[dict[str, float]] = []
    totals: list[float] = []
    cl = float("nan")
    for _ in range(reps):
        t0 = time.perf_counter()
        cl, part = ours_steady(STEADY_KM, STEADY_KN, a)
        totals.append(time.perf_counter() - t0)
        parts.append(part)
    med = float(np.median(totals))
    print(f"  total (lattice+assemble+LU+loads)  {summary(totals)}")
    for k in parts[0]:
        print(f"    {k:<9} {summary([p[k] for p in parts])}")
    verdict = "meets" if med <= STEADY_TARGET_S else "MISSES"
    print(
        f"  {verdict} the {STEADY_TARGET_S:g} s target; CL = {cl:.6e}, CL/alpha = {cl / a:.5f} /rad"
    )
    # Ours on the grid the other codes get (60 x 25 per half), for the CL check.
    ts, (cl_same, _) = repeat(lambda: ours_steady(STEADY_KM, EXT_KN_HALF, a), reps)
    return totals, cl, ts, cl_same


def bench_external(
    reps: int, ours_ts: list[float], ours_cl: float, same_ts: list[float], same_cl: float
) -> None:
    header(
        f"4. the same steady problem with AeroSandbox and PteraSoftware"
        f" (complete wing meshed {STEADY_KM} x {2 * EXT_KN_HALF} = {STEADY_KM * 2 * EXT_KN_HALF}"
        f" panels, alpha = {ALPHA_DEG} deg)"
    )
    a = np.radians(ALPHA_DEG)
    ours_t = float(np.median(ours_ts))
    print(
        f"  {'solver':<42}{'grid (complete wing)':<22}{'unknowns':>9}  {'median':>11}"
        f"  {'range':<21}{'t/ours':>7}  {'CL':>12} {'CL/alpha':>9} {'dCL vs same grid':>17}"
    )

    def row(
        name: str, grid: str, n: int, ts: list[float] | None, cl: float, note: str = ""
    ) -> None:
        if ts is None:
            tm, rg, ratio = "", "", ""
        else:
            arr = np.asarray(ts)
            tm = fmt_t(float(np.median(arr))).strip()
            rg = f"[{fmt_t(arr.min()).strip()} - {fmt_t(arr.max()).strip()}]"
            ratio = f"{float(np.median(arr)) / ours_t:.2f}"
        d = f"{(cl / same_cl - 1.0) * 100:+.3f} %"
        print(
            f"  {name:<42}{grid:<22}{n:>9}  {tm:>11}  {rg:<21}{ratio:>7}"
            f"  {cl:12.5e} {cl / a:9.5f} {d:>17}{note}"
        )

    half = STEADY_KN
    row(
        "rollwing_ros (section 3)",
        f"{STEADY_KM} x {2 * half} (image)",
        STEADY_KM * half,
        ours_ts,
        ours_cl,
        "  <- section 3; finer grid",
    )
    row(
        "rollwing_ros, same grid as theirs",
        f"{STEADY_KM} x {2 * EXT_KN_HALF} (image)",
        STEADY_KM * EXT_KN_HALF,
        same_ts,
        same_cl,
        "  <- reference for dCL",
    )

    cases: list[tuple[str, str, Callable[[int, int, float], tuple[float, int]]]] = [
        ("AeroSandbox VortexLatticeMethod", "aerosandbox", asb_steady),
        ("PteraSoftware SteadyHorseshoeVLM", "pterasoftware", ptera_steady),
    ]
    for name, dist, fn in cases:
        label = f"{name} {version_of(dist)}"
        try:
            t0 = time.perf_counter()
            fn(4, 2, ALPHA_DEG)  # import, JIT compile / cache load, first-call overheads
            t_first = time.perf_counter() - t0
            ts: list[float] = []
            res: tuple[float, int] = (float("nan"), 0)
            for _ in range(reps):
                t0 = time.perf_counter()
                res = fn(STEADY_KM, EXT_KN_HALF, ALPHA_DEG)
                ts.append(time.perf_counter() - t0)
            row(
                label,
                f"{STEADY_KM} x {2 * EXT_KN_HALF}",
                res[1],
                ts,
                res[0],
                f"  (warm-up on a 4x4 wing: {fmt_t(t_first).strip()})",
            )
            if dist == "pterasoftware" and reps > 1:
                cl_big, _ = fn(STEADY_KM, EXT_KN_HALF, ALPHA_BIG_DEG)
                ours_big, _ = ours_steady(STEADY_KM, EXT_KN_HALF, np.radians(ALPHA_BIG_DEG))
                print(
                    f"    at alpha = {ALPHA_BIG_DEG:g} deg PteraSoftware gives CL/alpha ="
                    f" {cl_big / np.radians(ALPHA_BIG_DEG):.5f} ({(cl_big / ours_big - 1) * 100:+.2f} %"
                    f" vs ours): its trailing legs follow the freestream, off the planar wake"
                )
        except ImportError as exc:
            print(
                f"  {label}: SKIPPED, not importable ({exc}); install with pip install -e '.[bench]'"
            )
        except Exception as exc:
            last = traceback.extract_tb(exc.__traceback__)[-1]
            print(
                f"  {label}: SKIPPED, its API failed: {type(exc).__name__}: {exc}"
                f" (at {os.path.basename(last.filename)}:{last.lineno})"
            )
    print(
        "  t/ours = time / our 3000-unknown solve (section 3). Ours solves the right half only (the"
        "\n  image is in the kernel); theirs mesh and solve the whole wing, so at equal unknowns our"
        "\n  grid is twice as fine. dCL compares each CL with ours on the identical 60 x 50 grid."
    )


# ---------------------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    ap.add_argument("--quick", action="store_true", help="fewer repeats (about 25 s)")
    ap.add_argument("--no-external", action="store_true", help="skip AeroSandbox/PteraSoftware")
    args = ap.parse_args(argv)
    quick = args.quick
    t_start = time.perf_counter()

    print("rollwing_ros aerodynamic-core benchmark" + (" (--quick)" if quick else ""))
    print(
        f"python {platform.python_version()} at {sys.prefix}; numpy {np.__version__}, scipy {scipy.__version__}"
    )
    print(
        f"cpu: {cpu_model()}, {os.cpu_count()} logical cores; load average {os.getloadavg()[0]:.2f}"
    )
    print(
        "single core: "
        + ", ".join(f"{v}={os.environ[v]}" for v in THREAD_VARS)
        + " (set by this script)"
    )
    for line in blas_info():
        print(f"  {line}")
    print("times: time.perf_counter, median [min - max] over n repeats")

    model = bench_model_build(5 if quick else 20)
    bench_step(model, batches=3 if quick else 7, per_batch=500 if quick else 2000)
    ours_ts, ours_cl, same_ts, same_cl = bench_steady(2 if quick else 5)
    if args.no_external:
        print("\n== 4. skipped (--no-external)")
    else:
        bench_external(1 if quick else 3, ours_ts, ours_cl, same_ts, same_cl)
    print(
        f"\ntotal benchmark time {time.perf_counter() - t_start:.1f} s; load average {os.getloadavg()[0]:.2f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
