"""Benchmark of the aeroelastic core (issue: rolling model). Prints medians; not a test.

Measures
  * the whole family of Fig. 7: 6 gearing ratios x 200 values of lambda, steady solutions with
    RE = (p l/U)/(p l/U)_rigid (target <= 0.5 s), model assembly excluded and reported apart;
  * one aeroelastic time step (predict, zero-inertia solve, commit) of the full-order model
    (1200 unknowns) and of the reduced-order model (R_a = 16, 32, 64), and their real-time
    factors at U = 25 m/s, where the physical step dt = dx c / U is 102 microseconds
    (target for the ROM: at least 100 times real time).

Timing with scripts/bench/timing.py (the benchmarks' shared helper).

Usage: python scripts/bench/bench_rolling.py [--repeats N] [--steps N]
"""

from __future__ import annotations

import argparse

import numpy as np
from timing import Timer, measure

from rollwing_ros.aeroelastic.config import load_config
from rollwing_ros.aeroelastic.rom import ModalBasis, ReducedOrderStepper
from rollwing_ros.aeroelastic.steady import SteadyAeroelastic
from rollwing_ros.aeroelastic.stepping import AeroStepper, FullOrderStepper, solve_zero_inertia


def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument(
        "--repeats",
        type=int,
        default=15,
        help="runs of the Fig. 7 family (max(3, N // 3) per stepper)",
    )
    ap.add_argument(
        "--steps", type=int, default=2000, help="time steps per timed run of each stepper"
    )
    args = ap.parse_args()

    cfg = load_config("numerical_study")
    with Timer() as t:
        model = SteadyAeroelastic(cfg.build_lattice(), cfg.elastic_axis)
    print(f"assemble + factorise the steady model (400 wing elements): {t.seconds:.3f} s")
    lam = np.linspace(0.06, 12.0, 200)

    def family() -> None:
        for r in (3.0, 2.0, 1.0, 0.0, -1.0, -2.0):
            flex = model.solve(lam, 1.0, r)
            rigid = model.solve(lam, 1.0, r, spring_locked=True)
            _ = flex.helix / rigid.helix

    print(
        "Fig. 7 family (6 r x 200 lambda):",
        measure(family, args.repeats).scaled(1e3).spread(" ms"),
        "target <= 500 ms",
    )

    rig = load_config("experimental_rig")
    u = 25.0
    sm = SteadyAeroelastic(rig.build_lattice(), rig.elastic_axis)
    dt_phys = sm.lattice.dx * rig.chord / u
    k_bar = 1.0 / rig.lam(u)
    fr = rig.friction_moment / rig.dynamic_pressure_scale(u)
    print(f"physical step at U = {u} m/s: dt = dx c/U = {dt_phys * 1e6:.1f} us")
    with Timer() as t:
        basis = ModalBasis.compute(sm.aero)
    print(f"eigen-decomposition for the ROM ({sm.lattice.n_unknowns} unknowns): {t.seconds:.2f} s")
    steppers: list[tuple[str, AeroStepper]] = [
        ("full order", FullOrderStepper(sm.aero, rig.elastic_axis))
    ]
    steppers += [
        (f"ROM R_a = {n}", ReducedOrderStepper(sm.aero, rig.elastic_axis, n, basis))
        for n in (16, 32, 64)
    ]
    n_steps = args.steps
    for name, st in steppers:

        def run(st: AeroStepper = st) -> None:
            st.reset()
            for _ in range(n_steps):
                s = solve_zero_inertia(st.predict(rig.eta_te, 0.0), k_bar, fr, False)
                st.commit(s.alpha, s.p_bar)

        ts = measure(run, max(3, args.repeats // 3)).scaled(1.0 / n_steps)
        print(
            f"{name:>14}: step {ts.scaled(1e6).spread(' us')}; real-time factor {dt_phys / ts.median:.1f}"
        )


if __name__ == "__main__":
    main()
