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
4. Validation cross-check, not a speed figure: the same steady problem with AeroSandbox's
   ``VortexLatticeMethod`` and PteraSoftware's ``SteadyHorseshoeVortexLatticeMethodSolver``
   (the optional ``bench`` extra, ``pip install -e '.[bench]'``), meshing the complete wing with
   the same number of panels, 3000 (60 chordwise x 50 spanwise, uniform spacing; neither
   exploits symmetry, so they solve 3000 unknowns). Printed: CL, CL/alpha and the difference
   from our solve on the identical grid (60 x 25 per half wing), so the reader sees the same
   problem was solved (that is the check: independent codes, identical grid), and, for
   reference only, the time ratio to our 3000-element solve. All run at alpha = 0.01 deg, where
   the linear (planar-wake) problem is the exact limit of the others' (PteraSoftware's trailing
   legs follow the freestream; that effect is shown once at 1 deg). A package that is missing
   or fails is reported as skipped.

Timing with scripts/bench/timing.py (the benchmarks' shared helper).

Usage: .venv/bin/python scripts/bench/bench_aero.py [--quick] [--no-external]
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
import traceback  # noqa: E402
from collections.abc import Callable  # noqa: E402

import numpy as np  # noqa: E402
import scipy  # noqa: E402
import scipy.linalg as sla  # noqa: E402
from timing import Stats, Timer, batch_means, figure, fmt_t, measure  # noqa: E402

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


def cl_of(lat: Lattice, g: np.ndarray) -> float:
    dp = loads.pressure(lat, g)
    return loads.total_lift_coefficient(lat, loads.local_lift_coefficient(lat, dp))


# ---------------------------------------------------------------------------- ours
def ours_steady(km: int, kn: int, alpha: float) -> tuple[float, dict[str, float]]:
    """Complete flat rectangular wing (right half + symmetric image), CL at ``alpha`` (rad)."""
    t = Timer()
    lat = Lattice.wing(span=1.0, root=0.0, km=km, kn=kn, n_wake=1, images="symmetric")
    m = VortexLattice.assemble(lat)
    t_assemble = t.lap()
    g = m.steady(m.downwash(alpha=alpha))
    t_solve = t.lap()
    cl = cl_of(lat, g)
    return cl, {"assemble": t_assemble, "lu+solve": t_solve, "loads": t.lap()}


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
    figure("1. paper 3-D wing (wing_lattice(): km=40, kn=10, n_wake=80): build and factorise", True)
    lat = wing_lattice()
    print(f"unknowns: {lat.n_unknowns} ({lat.n_wing} wing + {lat.kn * lat.n_wake} wake)")
    ts = measure(lambda: VortexLattice.assemble(lat), reps)
    model: VortexLattice = ts.result
    print(f"  VortexLattice.assemble   {ts.summary()}")
    print(f"  marcher()  (LU 400x400)  {measure(model.marcher, reps).summary()}")
    print(f"  steady_factor() (LU)     {measure(model.steady_factor, reps).summary()}")
    return model


def bench_step(model: VortexLattice, batches: int, per_batch: int) -> None:
    figure("2. one full-order unsteady step of the 1200-unknown model", True)
    lat = model.lattice
    dt = (CHORD_M / lat.km) / SPEED_MS
    mar = model.marcher()
    rhs = model.downwash(alpha=1.0)
    gh = [np.zeros(lat.n_wing), np.zeros(lat.kn * lat.n_wake)]

    def march() -> None:
        gh[0], gh[1] = mar.step(gh[0], gh[1], rhs)

    for _ in range(200):  # warm caches, leave the start transient
        march()
    calls: list[float] = []
    batch = batch_means(march, batches, per_batch, calls)
    single = Stats(calls)
    med = single.median
    p99 = single.percentile(99)
    print(
        f"real-time line dt = dx c/U = ({CHORD_M} m / {lat.km}) / {SPEED_MS:g} m/s = {dt * 1e6:.1f} us;"
        f" target <= {STEP_TARGET_S * 1e6:.0f} us"
    )
    print(f"  Marcher.step (per call)  {single.summary()}  p99 {fmt_t(p99).strip()}")
    print(f"    batch means ({per_batch} steps each): {batch.summary()}")
    verdict = "meets" if med <= STEP_TARGET_S else "MISSES"
    print(
        f"    median / dt = {med / dt:.2f}  (p99 / dt = {p99 / dt:.2f});"
        f" {verdict} the {STEP_TARGET_S * 1e6:.0f} us target"
    )

    # Naive dense step of Eq. 9.
    with Timer() as t_pre:
        a, b, t = model.system_matrices()
        lu = sla.lu_factor(a, check_finite=False)
        p_mat = np.ascontiguousarray(sla.lu_solve(lu, b, check_finite=False))
        r_mat = np.ascontiguousarray(sla.lu_solve(lu, t, check_finite=False))
    w = np.array([1.0, 0.0, 0.0, 0.0])
    n = a.shape[0]
    gam = [np.zeros(n)]

    def dense_step() -> None:
        gam[0] = r_mat @ w - p_mat @ gam[0]

    # Same dynamics? 50 steps from rest against the marcher.
    gh[:] = [np.zeros(lat.n_wing), np.zeros(lat.kn * lat.n_wake)]  # the marcher from rest too
    for _ in range(50):
        dense_step()
        march()
    err = float(np.max(np.abs(gam[0] - np.concatenate(gh))) / np.max(np.abs(gh[0])))
    dense = measure(dense_step, batches * max(per_batch // 4, 50))
    dmed = dense.median
    print(
        f"  naive dense step A^-1(T w - B G) ({n}x{n} matvec; A^-1 B, A^-1 T precomputed in"
        f" {fmt_t(t_pre.seconds).strip()}):"
    )
    print(
        f"                           {dense.summary()}  median / dt = {dmed / dt:.2f};"
        f" {dmed / med:.1f}x Marcher.step"
    )
    print(f"    agreement with Marcher.step after 50 steps: max |diff| / max |g| = {err:.1e}")

    # The step the twin takes: the same Eq. 9 with all 1200 unknowns, keeping only the
    # projections of Gamma the loads and the wake need (FullOrderStepper, compiled).
    from rollwing_ros.aeroelastic.stepping import FullOrderStepper

    fo = FullOrderStepper(model, 0.25)

    def fo_step() -> None:
        fo.predict(0.1, 0.0)
        fo.commit(0.0, 0.0)

    for _ in range(200):
        fo_step()
    proj = batch_means(fo_step, batches, per_batch)
    pmed = proj.median
    verdict = "meets" if pmed <= STEP_TARGET_S else "MISSES"
    print(
        f"  projected full-order step (FullOrderStepper predict + commit, batch means):"
        f" {proj.summary()}; median / dt = {pmed / dt:.3f}; {verdict} the target;"
        f" {med / pmed:.0f}x faster than Marcher.step"
    )


def bench_steady(reps: int) -> tuple[Stats, float, Stats, float]:
    figure(
        f"3. steady solve, complete flat rectangular wing AR 2: km={STEADY_KM} x kn={STEADY_KN}"
        f" = {STEADY_KM * STEADY_KN} elements + symmetric image, alpha = {ALPHA_DEG} deg",
        True,
    )
    a = np.radians(ALPHA_DEG)
    ours_steady(8, 4, a)  # warm-up (imports, first-call overheads)
    parts: list[dict[str, float]] = []

    def solve() -> float:
        cl, part = ours_steady(STEADY_KM, STEADY_KN, a)
        parts.append(part)
        return cl

    totals = measure(solve, reps)
    cl = float(totals.result)
    med = totals.median
    print(f"  total (lattice+assemble+LU+loads)  {totals.summary()}")
    for k in parts[0]:
        print(f"    {k:<9} {Stats([p[k] for p in parts]).summary()}")
    verdict = "meets" if med <= STEADY_TARGET_S else "MISSES"
    print(
        f"  {verdict} the {STEADY_TARGET_S:g} s target; CL = {cl:.6e}, CL/alpha = {cl / a:.5f} /rad"
    )
    # Ours on the grid the other codes get (60 x 25 per half), for the CL check.
    same = measure(lambda: ours_steady(STEADY_KM, EXT_KN_HALF, a)[0], reps)
    return totals, cl, same, float(same.result)


def bench_external(
    reps: int, ours_ts: Stats, ours_cl: float, same_ts: Stats, same_cl: float
) -> None:
    """Validation cross-check (not a speed figure): CL of AeroSandbox and PteraSoftware on the
    grid ours solves, each against ours; their times are printed beside it for reference."""
    figure(
        f"4. validation cross-check: the same steady problem with AeroSandbox and PteraSoftware"
        f" (complete wing meshed {STEADY_KM} x {2 * EXT_KN_HALF} = {STEADY_KM * 2 * EXT_KN_HALF}"
        f" panels, alpha = {ALPHA_DEG} deg); CL is the check, times are for reference",
        True,
    )
    a = np.radians(ALPHA_DEG)
    ours_t = ours_ts.median
    print(
        f"  {'solver':<42}{'grid (complete wing)':<22}{'unknowns':>9}  {'median':>11}"
        f"  {'range':<21}{'t/ours':>7}  {'CL':>12} {'CL/alpha':>9} {'dCL vs same grid':>17}"
    )

    def row(name: str, grid: str, n: int, ts: Stats | None, cl: float, note: str = "") -> None:
        if ts is None:
            tm, rg, ratio = "", "", ""
        else:
            tm = fmt_t(ts.median).strip()
            rg = ts.range()
            ratio = f"{ts.median / ours_t:.2f}"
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
            with Timer() as t_first:
                fn(4, 2, ALPHA_DEG)  # import, JIT compile / cache load, first-call overheads
            ts = measure(lambda fn=fn: fn(STEADY_KM, EXT_KN_HALF, ALPHA_DEG), reps)
            res: tuple[float, int] = ts.result if reps else (float("nan"), 0)
            row(
                label,
                f"{STEADY_KM} x {2 * EXT_KN_HALF}",
                res[1],
                ts,
                res[0],
                f"  (warm-up on a 4x4 wing: {fmt_t(t_first.seconds).strip()})",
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
                f"  {label}: SKIPPED (validation cross-check not run), not importable ({exc});"
                f" install with pip install -e '.[bench]'"
            )
        except Exception as exc:
            last = traceback.extract_tb(exc.__traceback__)[-1]
            print(
                f"  {label}: SKIPPED (validation cross-check not run), its API failed:"
                f" {type(exc).__name__}: {exc} (at {os.path.basename(last.filename)}:{last.lineno})"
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
    ap.add_argument(
        "--no-external",
        action="store_true",
        help="skip the validation cross-check against AeroSandbox/PteraSoftware (section 4)",
    )
    args = ap.parse_args(argv)
    quick = args.quick
    total = Timer()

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
        figure("4. validation cross-check skipped (--no-external)", True)
    else:
        bench_external(1 if quick else 3, ours_ts, ours_cl, same_ts, same_cl)
    print(f"\ntotal benchmark time {total.elapsed():.1f} s; load average {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
