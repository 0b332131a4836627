"""Does calibration's uncertainty hold? A coverage study of the posterior (issue 23, item 2).

Each case is one twin run under parameters drawn at random about the experimental rig's nominal
values (``draw_cases``): the torsional stiffness times U(0.8, 1.2), the breakaway moment times
U(0.8, 1.3), the sliding moment times U(0.6, 1.0) of the nominal sliding moment (never above the
breakaway), the trailing-edge factor U(0.7, 1.0) and the leading-edge factor U(0.6, 1.0); a
gearing ratio r = +1 or -1 (so the leading edge acts) and a noise seed of its own. The twin
records it as the sim node would (``record``: rollwing_ros.shadow_replay.run_twin, the ROM, the
R30A at 200 Hz with its noise, a tunnel quicker than the real one) through a short sweep, up and
down in 2 m/s steps (``SPEEDS_UP``, ``SPEEDS_DOWN``, ``dwell``); the bag is read as calibrate
reads it (measurements.read_run) and calibrated with its posterior
(prediction.calibrate_with_posterior) under FORMS["breakaway_sliding"], starting from the
NOMINAL values, never the truth (``run_case``). Each fitted parameter's truth is then inside
or outside the posterior's 95 % interval (Posterior.interval, as calibrate reports it), or the
parameter was held (the data determine only a combination of it with others: it is not in
Posterior.names) and is counted apart, neither covered nor missed. A case that raises counts each of its parameters as
``failed``: not covered.

``summarise`` counts: coverage per parameter and overall (the fraction of judged (case,
parameter) pairs inside), the Clopper-Pearson 95 % range of the coverage given the count, the
range of counts a calibrated 95 % interval gives over as many pairs (binomial 2.5-97.5 %), and the
mean interval width relative to the truth. The pairs of one case share one bag and one chain, so
they are not independent: the binomial ranges are a guide, narrower than the truth.

``run_study`` runs the cases over a process pool (one twin and one chain per process; the bag is
written afterwards in the same process, rollwing_ros.shadow_replay.twin_bag.write_bag, so no
process starts another). ``scripts/bench/bench_coverage.py`` is the study at benchmark size;
``tests/calibration/test_coverage.py`` a small one.
"""

from __future__ import annotations

import dataclasses
import math
import shutil
import tempfile
import time
import traceback
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats

from rollwing_ros.aeroelastic.config import RigConfig, load_config
from rollwing_ros.calibration.fit import Objective
from rollwing_ros.calibration.forms import FORMS, ModelForm
from rollwing_ros.calibration.measurements import Run, branch_name, read_run
from rollwing_ros.calibration.parameters import (
    BREAKAWAY,
    LE,
    SLIDING,
    STIFFNESS,
    TE,
)
from rollwing_ros.calibration.parameters import PARAMETERS as KNOWN
from rollwing_ros.calibration.prediction import calibrate_with_posterior
from rollwing_ros.calibration.stick_model import StickModel, starting_point
from rollwing_ros.rig.twin_config import TwinConfig, twin_from_dict
from rollwing_ros.ros.nodes import rig_params
from rollwing_ros.shadow_replay import Command, TwinRecord, description_dict, run_twin
from rollwing_ros.shadow_replay.twin_bag import write_bag

CONFIG = "experimental_rig"
FORM = "breakaway_sliding"
#: The parameters the study fits and judges (FORMS[FORM].fit), in report order.
PARAMETERS = (STIFFNESS, BREAKAWAY, SLIDING, TE, LE)
#: Short names for the report.
SHORT = {
    STIFFNESS: "stiffness",
    BREAKAWAY: "breakaway",
    SLIDING: "sliding",
    TE: "TE factor",
    LE: "LE factor",
}

#: The draws: factors on the nominal value (stiffness, friction), absolute (effectiveness).
FACTOR_RANGES = {STIFFNESS: (0.8, 1.2), BREAKAWAY: (0.8, 1.3), SLIDING: (0.6, 1.0)}
ABSOLUTE_RANGES = {TE: (0.7, 1.0), LE: (0.6, 1.0)}
GEARINGS = (1.0, -1.0)

#: The sweep: up from 4 to 30 m/s and down from 29 to 3 m/s in 2 m/s steps (the two branches'
#: speeds interleave, so the starts and stops of the two are bracketed at different points).
SPEEDS_UP = tuple(4.0 + 2.0 * k for k in range(14))
SPEEDS_DOWN = tuple(29.0 - 2.0 * k for k in range(14))
#: The twin as recorded: the ROM, the R30A at 200 Hz (its noise on, as configured), a tunnel
#: quicker than the real one (lag 0.3 s, 4 m/s^2), as tests/calibration/test_identification.py.
TWIN_VALUES: dict[str, Any] = {
    "aero_model": "rom",
    "r30a.sample_rate": 200.0,
    "tunnel.time_constant": 0.3,
    "tunnel.max_rate": 4.0,
}
STATE_RATE = 20.0
ORIGIN = 1.8e9
LEVEL = 0.95

INSIDE, OUTSIDE, HELD, FAILED = "inside", "outside", "held", "failed"
#: An interval wider than this fraction of its prior is reported as the prior's, not the data's.
PRIOR_LIMITED = 0.5


def dwell(u: float) -> float:
    """Sim seconds a setpoint is held: 5 s, or 150 m / U at low speed, where the rolling wing's
    aerodynamic damping (proportional to U) is weak and it takes longer to settle (a shorter
    dwell leaves the low-speed roll rates a few of their 1 % weights off the steady model)."""
    return max(5.0, 150.0 / u)


def schedule(speeds: Sequence[float], eta_te: float, eta_le: float) -> tuple[list[Command], float]:
    """One setpoint per speed held dwell(u) s, re-sent every 0.5 s (the command lease) with the
    surfaces; then the tunnel run down for 1 s. One controller, one sequence count. Returns the
    commands and the sim time they end at."""
    cmds: list[Command] = []
    t = 0.0
    for u in [*speeds, 0.0]:
        end = t + (dwell(u) if u > 0.0 else 1.0)
        while t < end - 1e-9:
            cmds.append(Command(round(t, 9), "tunnel", (u,), "coverage", len(cmds) + 1))
            cmds.append(
                Command(round(t, 9), "surfaces", (eta_te, eta_le), "coverage", len(cmds) + 1)
            )
            t += 0.5
        t = end
    return cmds, t


@dataclass(frozen=True)
class Setup:
    """The rig configuration as configured, its stick model, and the nominal parameter values
    (stick_model.starting_point): the calibration's start, and the centre of the draws."""

    cfg: RigConfig
    twin: TwinConfig
    model: StickModel
    nominal: dict[str, float]


@cache
def setup(config: str = CONFIG) -> Setup:
    """The Setup of ``config`` (built once per process)."""
    cfg = load_config(config)
    twin = twin_from_dict(cfg.extra["twin"])
    model = StickModel(cfg)
    return Setup(cfg, twin, model, starting_point(model, cfg, twin))


@dataclass(frozen=True)
class Case:
    """One run of the study: the true parameters, the gearing ratio, the seeds."""

    index: int
    truth: dict[str, float]
    gearing: float
    noise_seed: int
    mcmc_seed: int


def draw_cases(n: int, seed: int, nominal: dict[str, float]) -> list[Case]:
    """``n`` cases drawn from ``seed`` about ``nominal`` (module docstring)."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        truth = {
            name: nominal[name] * float(rng.uniform(*FACTOR_RANGES[name]))
            for name in (STIFFNESS, BREAKAWAY)
        }
        sliding = nominal[SLIDING] * float(rng.uniform(*FACTOR_RANGES[SLIDING]))
        truth[SLIDING] = min(sliding, truth[BREAKAWAY])
        for name, (lo, hi) in ABSOLUTE_RANGES.items():
            truth[name] = float(rng.uniform(lo, hi))
        gearing = float(GEARINGS[int(rng.integers(len(GEARINGS)))])
        noise_seed, mcmc_seed = (int(s) for s in rng.integers(0, 2**31 - 1, size=2))
        out.append(Case(i, truth, gearing, noise_seed, mcmc_seed))
    return out


def record(case: Case, bag: Path, config: str = CONFIG) -> TwinRecord:
    """Record ``case``'s run as a bag at ``bag`` (the twin first, then the bag, one process)."""
    s = setup(config)
    cfg, twin = rig_params.apply(s.cfg, s.twin, {**case.truth, **TWIN_VALUES})
    cmds, until = schedule([*SPEEDS_UP, *SPEEDS_DOWN], cfg.eta_te, case.gearing * cfg.eta_te)
    description = description_dict(cfg, twin, case.noise_seed, ORIGIN, STATE_RATE, config)
    rec = run_twin(
        cfg,
        twin,
        cmds,
        until,
        seed=case.noise_seed,
        state_rate=STATE_RATE,
        origin=ORIGIN,
        description=description,
    )
    write_bag(rec, bag)
    return rec


@dataclass
class Judged:
    """One parameter of one case: its truth, where the calibration started, what it found."""

    name: str
    truth: float
    start: float
    status: str  # INSIDE, OUTSIDE, HELD or FAILED
    low: float = math.nan
    high: float = math.nan
    median: float = math.nan
    #: The least-squares value (calibration.fit), before the posterior.
    fitted: float = math.nan
    #: Why it was held (calibration.fit's reason), or the failure.
    reason: str = ""
    #: The interval's width as a fraction of the prior's (parameters with absolute bounds, the
    #: effectiveness factors; NaN for the others, whose priors are factors 0.02-20 on the fit):
    #: near 1, the data hardly narrowed the prior and the interval's coverage says little.
    prior_share: float = math.nan

    @property
    def width(self) -> float:
        """The interval's width relative to the truth (NaN: no interval)."""
        return (self.high - self.low) / abs(self.truth)

    @property
    def prior_limited(self) -> bool:
        """The interval spans more than PRIOR_LIMITED of its prior (``prior_share``)."""
        return self.prior_share > PRIOR_LIMITED

    @property
    def z(self) -> float:
        """Where the truth lies in the interval: -1 at its low end, +1 at its high end."""
        mid, half = 0.5 * (self.high + self.low), 0.5 * (self.high - self.low)
        return (self.truth - mid) / half if half > 0.0 else math.nan


@dataclass
class CaseResult:
    """What one case gave: each parameter judged, with the run's particulars and timings."""

    case: Case
    judged: list[Judged]
    points: int = 0
    events: int = 0
    #: The measured events, "rising start", "falling stop", ..., in the order measured.
    event_kinds: list[str] = field(default_factory=list)
    trips: int = 0
    rejected: int = 0
    acceptance: float = math.nan
    autocorrelation: float | None = None
    sigma_event: float = math.nan
    sigma_rate: float = math.nan
    #: At the truth: the RMS of the rolling points' roll-rate residuals and of the events'
    #: residuals, each over its stated standard deviation (measurements.py's weights; about 1
    #: if the weights are what the data scatter by), and the largest rate residual so.
    rate_z_rms: float = math.nan
    rate_z_max: float = math.nan
    event_z_rms: float = math.nan
    record_seconds: float = 0.0
    calibrate_seconds: float = 0.0
    seconds: float = 0.0
    error: str = ""
    notes: list[str] = field(default_factory=list)

    @property
    def friction_bracketed(self) -> bool:
        """A start and a stop measured on each branch: the wing broke free and stopped going
        up and going down, so both friction moments are bracketed by events."""
        return {f"{b} {k}" for b in ("rising", "falling") for k in ("start", "stop")} <= set(
            self.event_kinds
        )


def judge(
    posterior_names: Sequence[str],
    interval: Callable[[str], tuple[float, float]],
    median: Callable[[str], float],
    truth: dict[str, float],
    start: dict[str, float],
    fitted: dict[str, float],
    held: dict[str, str],
    names: Iterable[str] = PARAMETERS,
    bounds: dict[str, tuple[float, float]] | None = None,
) -> list[Judged]:
    """Each of ``names``: inside or outside its posterior interval, or held (not in the
    posterior's names; ``held`` gives the reason). ``bounds`` replace parameters.PARAMETERS'
    bounds of the absolute parameters (the form's), for ``prior_share``."""
    out = []
    for n in names:
        j = Judged(n, truth[n], start[n], HELD, fitted=fitted.get(n, math.nan))
        if n in posterior_names:
            j.low, j.high = interval(n)
            j.median = median(n)
            j.status = INSIDE if j.low <= truth[n] <= j.high else OUTSIDE
            if not KNOWN[n].relative:
                lo, hi = (bounds or {}).get(n, (KNOWN[n].lo, KNOWN[n].hi))
                j.prior_share = (j.high - j.low) / (hi - lo)
        else:
            j.reason = held.get(n, "not in the posterior")
        out.append(j)
    return out


def reweight(run: Run, rate_weight: tuple[float, float]) -> None:
    """Give every steady point of ``run`` the roll-rate weight max(rel |p|, abs) rad/s instead
    of measurements.py's (RATE_REL, RATE_ABS): the study's probe of those weights."""
    rel, floor = rate_weight
    run.points = [
        dataclasses.replace(p, sigma=max(rel * abs(p.roll_rate), floor)) for p in run.points
    ]


def residuals_at_truth(
    model: StickModel, run: Run, truth: dict[str, float]
) -> tuple[float, float, float]:
    """RMS and largest |residual / stated sd| of the rolling points' roll rates, and RMS of the
    events', at ``truth`` (calibration.fit.Objective: a missing event counts its MISSING)."""
    obj = Objective(model, [run])
    r = obj(truth)[:-1]  # (the last is the sliding <= breakaway penalty)
    n_rates = sum(p.direction != 0 for p in run.points)
    rates, events = r[:n_rates], r[n_rates:]

    def rms(a: Any) -> float:
        return float(np.sqrt(np.mean(np.square(a)))) if len(a) else math.nan

    return rms(rates), float(np.max(np.abs(rates))) if n_rates else math.nan, rms(events)


def run_case(
    case: Case,
    workdir: str | Path,
    steps: int = 600,
    config: str = CONFIG,
    keep_bag: bool = False,
    rate_weight: tuple[float, float] | None = None,
) -> CaseResult:
    """Record, read, calibrate and judge one case (a failure is caught and reported: its
    parameters count FAILED). ``rate_weight`` (rel, abs): see ``reweight`` (None: the weights
    measurements.py states)."""
    s = setup(config)
    form: ModelForm = FORMS[FORM]
    t0 = time.perf_counter()
    bag = Path(workdir) / f"case{case.index:03d}"
    result = CaseResult(case, [])
    try:
        if bag.exists():
            shutil.rmtree(bag)
        rec = record(case, bag, config)
        t1 = time.perf_counter()
        last = rec.safety[-1][1] if rec.safety else {}
        result.trips = int(last.get("trips", 0)) + int(last.get("emergency_stops", 0))
        result.rejected = int(last.get("commands_rejected", 0))
        run = read_run(bag)
        result.points, result.events = len(run.points), len(run.events)
        result.event_kinds = [f"{branch_name(e.branch)} {e.kind}" for e in run.events]
        result.notes += run.excluded
        if rate_weight is not None:
            reweight(run, rate_weight)
        truth = {**form.start(s.nominal), **case.truth}
        result.rate_z_rms, result.rate_z_max, result.event_z_rms = residuals_at_truth(
            s.model, run, truth
        )
        cal = calibrate_with_posterior(
            s.model, [run], s.nominal, form, steps=steps, seed=case.mcmc_seed
        )
        post = cal.posterior
        result.judged = judge(
            post.names,
            lambda n: post.interval(n, LEVEL),
            post.median,
            case.truth,
            form.start(s.nominal),
            cal.fit.values,
            cal.fit.held,
            bounds=form.bounds,
        )
        result.acceptance = post.acceptance
        result.autocorrelation = post.autocorrelation
        result.sigma_event = float(np.median(post.sigma_event))
        result.sigma_rate = float(np.median(post.sigma_rate))
        result.record_seconds = t1 - t0
        result.calibrate_seconds = time.perf_counter() - t1
    except Exception as err:  # a case that fails is counted and reported
        result.error = f"{type(err).__name__}: {err}"
        result.notes.append(traceback.format_exc())
        result.judged = [
            Judged(n, case.truth[n], s.nominal[n], FAILED, reason=result.error) for n in PARAMETERS
        ]
    finally:
        if not keep_bag:
            shutil.rmtree(bag, ignore_errors=True)
    result.seconds = time.perf_counter() - t0
    return result


@dataclass
class Study:
    """The cases' results (in case order) and the wall time of the whole study."""

    results: list[CaseResult]
    wall_seconds: float
    workers: int
    steps: int
    seed: int
    rate_weight: tuple[float, float] | None = None


def run_study(
    n: int,
    seed: int = 0,
    workers: int = 2,
    steps: int = 600,
    workdir: str | Path | None = None,
    config: str = CONFIG,
    progress: Callable[[CaseResult], None] | None = None,
    rate_weight: tuple[float, float] | None = None,
) -> Study:
    """``n`` cases drawn from ``seed``, run over ``workers`` processes (1: in this process);
    ``progress`` is called with each case's result as it completes; ``rate_weight``: see
    ``run_case``."""
    t0 = time.perf_counter()
    cases = draw_cases(n, seed, setup(config).nominal)
    with tempfile.TemporaryDirectory(prefix="coverage-") as tmp:
        where = Path(workdir) if workdir is not None else Path(tmp)
        where.mkdir(parents=True, exist_ok=True)
        results: list[CaseResult] = []
        if workers <= 1:
            for c in cases:
                results.append(run_case(c, where, steps, config, rate_weight=rate_weight))
                if progress:
                    progress(results[-1])
        else:
            with ProcessPoolExecutor(max_workers=workers) as pool:
                futures = [
                    pool.submit(run_case, c, where, steps, config, rate_weight=rate_weight)
                    for c in cases
                ]
                for f in as_completed(futures):
                    results.append(f.result())
                    if progress:
                        progress(results[-1])
    results.sort(key=lambda r: r.case.index)
    return Study(results, time.perf_counter() - t0, max(workers, 1), steps, seed, rate_weight)


def clopper_pearson(k: int, n: int, level: float = LEVEL) -> tuple[float, float]:
    """The exact (Clopper-Pearson) ``level`` range of a binomial proportion, ``k`` of ``n``."""
    if n == 0:
        return math.nan, math.nan
    a = 0.5 * (1.0 - level)
    lo = 0.0 if k == 0 else float(stats.beta.ppf(a, k, n - k + 1))
    hi = 1.0 if k == n else float(stats.beta.ppf(1.0 - a, k + 1, n - k))
    return lo, hi


def expected_range(n: int, p: float = LEVEL, level: float = LEVEL) -> tuple[int, int]:
    """The central ``level`` range of the count inside among ``n`` independent pairs when the
    intervals cover with probability ``p``."""
    a = 0.5 * (1.0 - level)
    return int(stats.binom.ppf(a, n, p)), int(stats.binom.ppf(1.0 - a, n, p))


@dataclass
class Tally:
    """Counts of one parameter (or of all): judged = inside + outside + failed."""

    name: str
    inside: int = 0
    outside: int = 0
    held: int = 0
    failed: int = 0
    #: Of the judged: intervals wider than PRIOR_LIMITED of their prior.
    prior_limited: int = 0
    widths: list[float] = field(default_factory=list)

    def add(self, j: Judged) -> None:
        if j.status == INSIDE:
            self.inside += 1
        elif j.status == OUTSIDE:
            self.outside += 1
        elif j.status == HELD:
            self.held += 1
        else:
            self.failed += 1
        if j.status in (INSIDE, OUTSIDE):
            self.widths.append(j.width)
            self.prior_limited += int(j.prior_limited)

    @property
    def judged(self) -> int:
        return self.inside + self.outside + self.failed

    @property
    def coverage(self) -> float:
        return self.inside / self.judged if self.judged else math.nan

    @property
    def range95(self) -> tuple[float, float]:
        return clopper_pearson(self.inside, self.judged)

    @property
    def mean_width(self) -> float:
        return float(np.mean(self.widths)) if self.widths else math.nan

    @property
    def median_width(self) -> float:
        return float(np.median(self.widths)) if self.widths else math.nan

    @property
    def max_width(self) -> float:
        return float(np.max(self.widths)) if self.widths else math.nan


def summarise(
    results: Sequence[CaseResult], skip_prior_limited: bool = False
) -> tuple[dict[str, Tally], Tally]:
    """Per parameter and over all: the tallies (``skip_prior_limited``: leaving out the
    intervals that are mostly their prior's)."""
    per = {n: Tally(n) for n in PARAMETERS}
    total = Tally("all")
    for r in results:
        for j in r.judged:
            if skip_prior_limited and j.status in (INSIDE, OUTSIDE) and j.prior_limited:
                continue
            per[j.name].add(j)
            total.add(j)
    return per, total


def table(per: dict[str, Tally], total: Tally) -> list[str]:
    """The coverage table."""
    lines = [
        f"{'parameter':<10} {'inside':>6} {'judged':>6} {'held':>4} {'failed':>6} "
        f"{'prior':>5}  {'coverage':>8}  {'95 % range (CP)':>17}  "
        f"{'width/truth: mean':>17} {'median':>7} {'max':>7}",
    ]
    for t in [*per.values(), total]:
        lo, hi = t.range95
        label = "overall" if t is total else SHORT[t.name]
        lines.append(
            f"{label:<10} {t.inside:>6} {t.judged:>6} {t.held:>4} {t.failed:>6} "
            f"{t.prior_limited:>5}  {_pct(t.coverage):>8}  {_pct(lo):>7} - {_pct(hi):<7}  "
            f"{_pct(t.mean_width):>17} {_pct(t.median_width):>7} {_pct(t.max_width):>7}"
        )
    return lines


def report(study: Study) -> list[str]:
    """The study as text: the table, the ranges, the timings, the cases."""
    per, total = summarise(study.results)
    res = study.results
    weights = (
        "measurements.py's roll-rate weights"
        if study.rate_weight is None
        else f"roll-rate weights max({study.rate_weight[0]:g} |p|, {study.rate_weight[1]:g} "
        "rad/s) in place of measurements.py's"
    )
    lines = [
        f"{len(res)} cases (seed {study.seed}), {study.workers} worker(s), {study.steps} MCMC "
        f"steps per walker; form {FORM} from the nominal values; {weights}; "
        f"the posterior's {int(100 * LEVEL)} % intervals (Posterior.interval)",
        "",
        *table(per, total),
        f"(held: not in the posterior, neither covered nor missed; prior: of the judged, "
        f"intervals wider than {int(100 * PRIOR_LIMITED)} % of their prior's range)",
    ]
    if total.judged:
        a, b = expected_range(total.judged)
        lines += [
            "",
            f"overall {total.inside} of {total.judged} pairs inside: {_pct(total.coverage)} "
            f"(Clopper-Pearson 95 % range {_pct(total.range95[0])} - {_pct(total.range95[1])});",
            f"  calibrated 95 % intervals over {total.judged} independent pairs give {a}-{b} "
            f"inside ({_pct(a / total.judged)} - {_pct(b / total.judged)}); the pairs of one "
            "case share a bag and a chain, so the true spread is wider",
        ]
        _, data = summarise(res, skip_prior_limited=True)
        if data.judged != total.judged:
            lo, hi = data.range95
            lines.append(
                f"  without the prior-limited intervals: {data.inside} of {data.judged} inside, "
                f"{_pct(data.coverage)} (Clopper-Pearson {_pct(lo)} - {_pct(hi)})"
            )
    ok = [r for r in res if not r.error]
    if ok:
        rec = [r.record_seconds for r in ok]
        cal = [r.calibrate_seconds for r in ok]
        whole = [r.seconds for r in ok]
        acc = [r.acceptance for r in ok]
        taus = [r.autocorrelation for r in ok if r.autocorrelation is not None]
        rz = [r.rate_z_rms for r in ok if math.isfinite(r.rate_z_rms)]
        rzmax = [r.rate_z_max for r in ok if math.isfinite(r.rate_z_max)]
        ez = [r.event_z_rms for r in ok if math.isfinite(r.event_z_rms)]
        lines += [
            "",
            f"per case: median {np.median(whole):.2f} s (min {min(whole):.2f}, max "
            f"{max(whole):.2f}): recording {np.median(rec):.2f} s, calibration {np.median(cal):.2f} s",
            f"chains: acceptance median {np.median(acc):.2f}; autocorrelation time median "
            f"{np.median(taus):.1f} steps (max {max(taus):.1f}) of {study.steps}"
            if taus
            else "chains: no autocorrelation time",
            f"discrepancy scales (posterior medians): events median "
            f"{np.median([r.sigma_event for r in ok]):.3f} m/s, roll rates median "
            f"{np.median([r.sigma_rate for r in ok]):.2g} rad/s",
        ]
        if rz and ez:
            lines.append(
                f"residuals at the truth over their stated sds: roll rates RMS median "
                f"{np.median(rz):.3f} (largest |z| of any point {max(rzmax):.2f}), events RMS "
                f"median {np.median(ez):.2f} (calibrated weights: about 1)"
            )
    lines.append(f"total wall time {study.wall_seconds:.1f} s")
    missed = [(r, j) for r in res for j in r.judged if j.status != INSIDE]
    if missed:
        lines += ["", "not inside:"]
        for r, j in missed:
            c = r.case
            where = (
                f"truth {j.truth:.5g} outside [{j.low:.5g}, {j.high:.5g}] (z {j.z:+.2f}), "
                f"least squares {j.fitted:.5g}"
                if j.status == OUTSIDE
                else f"{j.status}: {j.reason}"
            )
            lines.append(f"  case {c.index:>3} r = {c.gearing:+.0f} {SHORT[j.name]:<10} {where}")
    lines += ["", "cases (truth / nominal; z: the truth's place in its interval, -1 .. +1):"]
    nominal = setup().nominal
    for r in res:
        c = r.case
        flags = "".join(
            {INSIDE: "+", OUTSIDE: "x", HELD: "h", FAILED: "!"}[j.status] for j in r.judged
        )
        truth = " ".join(f"{c.truth[n] / nominal[n]:.3f}" for n in PARAMETERS)
        z = " ".join(f"{j.z:+.2f}" if math.isfinite(j.z) else "  -  " for j in r.judged)
        extra = f" trips {r.trips}" if r.trips else ""
        extra += f" ERROR {r.error}" if r.error else ""
        lines.append(
            f"  {c.index:>3} r = {c.gearing:+.0f}  {truth}  [{flags}]  z {z}  "
            f"{r.points} points {r.events} events {r.seconds:5.1f} s{extra}"
        )
    lines.append(
        "  ([+] inside, [x] outside, [h] held, [!] failed; order: "
        + ", ".join(SHORT[n] for n in PARAMETERS)
        + ")"
    )
    return lines


def _pct(x: float) -> str:
    return "-" if not math.isfinite(x) else f"{100.0 * x:.1f} %"
