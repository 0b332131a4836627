"""The posterior of a model form's parameters given measured runs, by MCMC (emcee's
affine-invariant ensemble sampler), and prediction intervals propagated through the stick model.

Likelihood. Each measured event speed u_i (a start or a stop) is the model's event speed plus a
reading error of the stated standard deviation s_i (paper_speeds.yaml: 0.3 m/s; a bag's event:
its bracket, measurements.py) plus a model discrepancy of standard deviation sigma_event (m/s),
common to every event and estimated with the parameters:
u_i ~ N(model_i(theta), s_i^2 + sigma_event^2). An event the model does not produce counts
MISSING_SPEED m/s of error. Each rolling steady point's roll rate likewise, with its stated
weight (measurements.py) and a discrepancy sigma_rate (rad/s). So the scatter the model cannot
explain widens the intervals instead of being assumed away, and there are no degrees of freedom
to count: the posterior carries the uncertainty of the discrepancy itself.

Priors. Each parameter uniform within the form's bounds (calibration.forms; the sliding moment at
most the breakaway); each discrepancy log-uniform (Jeffreys) over DISCREPANCY_RANGE.

A parameter no datum depends on (calibration.fit: insensitive; the leading edge on r = 0 runs) is
drawn from its prior range (parameters.FitParameter.prior: for a control surface's factor the
plain-flap range 0.7-1.0), so that a prediction where it acts carries what is not known of it;
one the data determine only in a combination with others is held, as the fit holds it; a
parameter of the form not fitted is fixed. The walkers start in a small ball about the
least-squares solution.

Prediction. For each of ``draws`` posterior samples, the held-out runs' event speeds and roll-rate
curves from the stick model, plus (for the events) a reading error and the discrepancy drawn from
their distributions: the 2.5 and 97.5 % points are the 95 % prediction interval.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rollwing_ros.calibration.crossval import MISSING_SPEED, event_speeds
from rollwing_ros.calibration.fit import DIVERGED, FitResult, Objective, _Scaled
from rollwing_ros.calibration.forms import ModelForm
from rollwing_ros.calibration.measurements import Run
from rollwing_ros.calibration.parameters import BREAKAWAY, PARAMETERS, SLIDING
from rollwing_ros.calibration.stick_model import StickModel, roll_rate_along

FloatArray = NDArray[np.floating[Any]]

#: Log-uniform prior ranges of the discrepancy scales (events m/s, roll rates rad/s) and of the
#: factor on the roll rates' stated weights (``rate_scale``: measurements.py states them as an
#: upper bound, 1 % or 0.02 rad/s, far above a steady window's scatter on the twin).
#: Whether the factor on the stated roll-rate weights is estimated (docs/benchmarks/
#: bench_coverage.txt: with it the intervals are 10-100 times narrower and cover 88 % of the
#: truths, below the 90 % a 95 % interval must reach; with the stated weights, see there).
ESTIMATE_RATE_SCALE = False
DISCREPANCY_RANGE = {"event": (0.01, 10.0), "rate": (1e-4, 10.0), "rate_scale": (1e-3, 10.0)}


@dataclass
class Posterior:
    """Samples (rows) of the fitted parameters and the discrepancy scales."""

    names: list[str]
    samples: FloatArray  # (n, len(names)) in parameter units
    sigma_event: FloatArray  # (n,) m/s (zeros: no events)
    sigma_rate: FloatArray  # (n,) rad/s (zeros: no rolling points)
    base: dict[str, float]
    ties: dict[str, str]
    acceptance: float
    autocorrelation: float | None
    steps: int
    walkers: int
    log_prob_max: float = math.nan
    notes: list[str] = field(default_factory=list)
    #: Samples of the factor on the roll rates' stated weights (zeros: no rolling points).
    rate_scale: FloatArray = field(default_factory=lambda: np.zeros(0))
    #: Parameters the data do not determine (alone), drawn from their prior.
    from_prior: list[str] = field(default_factory=list)

    def theta(self, i: int) -> dict[str, float]:
        out = dict(self.base)
        out.update({n: float(v) for n, v in zip(self.names, self.samples[i], strict=True)})
        for tied, source in self.ties.items():
            out[tied] = out[source]
        return out

    def median_theta(self) -> dict[str, float]:
        """Every parameter at its posterior median (ties applied)."""
        out = dict(self.base)
        out.update({n: self.median(n) for n in self.names})
        for tied, source in self.ties.items():
            out[tied] = out[source]
        return out

    def interval(self, name: str, level: float = 0.95) -> tuple[float, float]:
        """The shortest interval holding ``level`` of the samples of ``name`` (the highest-
        posterior-density interval of a unimodal posterior). Unlike the central one it keeps a
        bound where the posterior piles up against it (an effectiveness factor at 1.0)."""
        col = np.sort(self.samples[:, self.names.index(name)])
        k = max(1, math.ceil(level * col.size))
        if k >= col.size:
            return float(col[0]), float(col[-1])
        widths = col[k - 1 :] - col[: col.size - k + 1]
        i = int(np.argmin(widths))
        return float(col[i]), float(col[i + k - 1])

    def median(self, name: str) -> float:
        return float(np.median(self.samples[:, self.names.index(name)]))


class LogPosterior:
    """log p(theta, log sigma_event, log sigma_rate | runs), up to a constant."""

    def __init__(
        self,
        model: StickModel,
        runs: list[Run],
        start: dict[str, float],
        names: list[str],
        form: ModelForm,
        prior_only: tuple[str, ...] = (),
    ):
        self.model, self.runs, self.start, self.names = model, runs, start, names
        limits = dict(form.bounds)
        for n in prior_only:
            prior = form.priors.get(n, PARAMETERS[n].prior)
            if prior is not None:
                limits[n] = prior
        self.scaled = _Scaled(start, names, form.ties, limits)
        self.ties = form.ties
        self.objective = Objective(model, runs)
        self.n_events = sum(len(r.events) for r in runs)
        self.n_rates = self.objective.n_rates
        self.extra = [
            k
            for k, n in (
                ("event", self.n_events),
                ("rate", self.n_rates),
                ("rate_scale", self.n_rates if ESTIMATE_RATE_SCALE else 0),
            )
            if n
        ]

    @property
    def ndim(self) -> int:
        return len(self.names) + len(self.extra)

    def theta(self, x: FloatArray) -> dict[str, float]:
        return self.scaled.theta(x[: len(self.names)], self.start)

    def residuals(
        self, theta: dict[str, float]
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Event residuals m/s and their reading sds; rate residuals rad/s and their sds."""
        ev, ev_s, rt, rt_s = [], [], [], []
        rates = self.objective.rate_residuals(theta)
        for run, (d, s) in zip(self.runs, rates, strict=True):
            if d.size:
                rt.extend(np.where(np.isfinite(d), d, DIVERGED * s).tolist())
                rt_s.extend(s.tolist())
            if run.events:
                for e, p in zip(run.events, event_speeds(self.model, run, theta), strict=True):
                    ev.append(MISSING_SPEED if p is None else p - e.speed)
                    ev_s.append(e.sigma)
        return np.asarray(ev), np.asarray(ev_s), np.asarray(rt), np.asarray(rt_s)

    def __call__(self, x: FloatArray) -> float:
        n = len(self.names)
        sc = self.scaled
        if np.any(x[:n] < sc.lo) or np.any(x[:n] > sc.hi):
            return -math.inf
        scales = {}
        for k, v in zip(self.extra, x[n:], strict=True):
            lo, hi = DISCREPANCY_RANGE[k]
            if not (math.log(lo) <= v <= math.log(hi)):
                return -math.inf
            scales[k] = math.exp(v)
        theta = self.theta(x)
        if SLIDING not in self.ties and theta[SLIDING] > theta[BREAKAWAY]:
            return -math.inf
        ev, ev_s, rt, rt_s = self.residuals(theta)
        if rt.size and "rate_scale" in scales:
            rt_s = rt_s * scales["rate_scale"]
        out = 0.0
        for r, s, k in ((ev, ev_s, "event"), (rt, rt_s, "rate")):
            if r.size:
                var = s**2 + scales[k] ** 2
                out -= 0.5 * float(np.sum(r**2 / var + np.log(var)))
        return out if math.isfinite(out) else -math.inf


def sample(
    model: StickModel,
    runs: list[Run],
    fit: FitResult,
    form: ModelForm,
    steps: int = 400,
    burn: int | None = None,
    seed: int = 0,
) -> Posterior:
    """MCMC about the least-squares solution ``fit`` of ``form`` on ``runs`` (``burn``: the
    steps discarded, half of them unless given)."""
    import emcee

    burn = steps // 2 if burn is None else burn
    # what the data do not determine at all, or only in a combination, is drawn from its prior
    # where it has one (a control surface's factor), not held at a value the data do not give
    from_prior = [
        n
        for n in fit.held
        if n in fit.insensitive or form.priors.get(n, PARAMETERS[n].prior) is not None
    ]
    names = [*fit.fitted, *from_prior]
    start = dict(fit.values)
    lp = LogPosterior(model, runs, start, names, form, tuple(from_prior))
    ndim = lp.ndim
    walkers = max(2 * ndim + 4, 12)
    rng = np.random.default_rng(seed)
    x0 = lp.scaled.x0()
    ev, ev_s, rt, rt_s = lp.residuals(start)
    init_extra = []
    for k, r, s in (("event", ev, ev_s), ("rate", rt, rt_s)):
        if k in lp.extra:
            lo, hi = DISCREPANCY_RANGE[k]
            excess = float(np.mean(r**2) - np.mean(s**2))
            init_extra.append(math.log(min(max(math.sqrt(max(excess, lo * lo)), lo), hi)))
    if "rate_scale" in lp.extra:
        lo, hi = DISCREPANCY_RANGE["rate_scale"]
        k0 = math.sqrt(float(np.mean((rt / rt_s) ** 2)))
        init_extra.append(math.log(min(max(k0, lo), hi)))
    spread = np.maximum(np.abs(x0), 1e-3) * 0.01
    for i, nm in enumerate(names):
        if nm in from_prior or nm in fit.at_bound:  # over the whole prior
            centre_i = 0.5 * (lp.scaled.lo[i] + lp.scaled.hi[i])
            x0[i], spread[i] = centre_i, 0.25 * (lp.scaled.hi[i] - lp.scaled.lo[i])
    spread = np.concatenate([spread, np.full(len(init_extra), 0.1)])
    centre = np.concatenate([x0, np.asarray(init_extra)])
    p0: list[FloatArray] = []
    while len(p0) < walkers:
        trial = centre + spread * rng.standard_normal(ndim)
        if math.isfinite(lp(trial)):
            p0.append(trial)
        elif len(p0) == 0 and not math.isfinite(lp(centre)):
            trial = centre.copy()
            trial[: len(x0)] = np.clip(trial[: len(x0)], lp.scaled.lo + 1e-9, lp.scaled.hi - 1e-9)
            p0.append(trial)
    sampler = emcee.EnsembleSampler(walkers, ndim, lp)
    sampler.random_state = np.random.RandomState(int(rng.integers(2**31))).get_state()
    with np.errstate(invalid="ignore"):  # a proposal outside the prior: -inf - -inf, refused
        sampler.run_mcmc(np.asarray(p0), steps, progress=False)
    chain = sampler.get_chain(discard=burn, flat=True)
    emcee_log = logging.getLogger("emcee.autocorr")
    level = emcee_log.level
    emcee_log.setLevel(logging.ERROR)  # a short chain's estimate is reported, not warned of
    try:
        tau: float | None = float(np.max(sampler.get_autocorr_time(discard=burn, quiet=True)))
    except Exception:
        tau = None
    finally:
        emcee_log.setLevel(level)
    n = len(names)
    scale = lp.scaled.scale
    samples = chain[:, :n] * scale
    extra = {k: np.exp(chain[:, n + i]) for i, k in enumerate(lp.extra)}
    drawn = list(from_prior)
    zeros = np.zeros(chain.shape[0])
    return Posterior(
        names=names,
        samples=samples,
        sigma_event=extra.get("event", zeros),
        sigma_rate=extra.get("rate", zeros),
        base=start,
        ties=dict(form.ties),
        acceptance=float(np.mean(sampler.acceptance_fraction)),
        autocorrelation=tau,
        steps=steps,
        walkers=walkers,
        log_prob_max=float(np.max(sampler.get_log_prob(discard=burn, flat=True))),
        rate_scale=extra.get("rate_scale", zeros),
        from_prior=drawn,
    )


def _draw_indices(post: Posterior, draws: int, seed: int) -> NDArray[np.int_]:
    rng = np.random.default_rng(seed)
    n = post.samples.shape[0]
    return rng.choice(n, size=min(draws, n), replace=False)


def predict_events(
    model: StickModel,
    post: Posterior,
    runs: list[Run],
    draws: int = 1000,
    level: float = 0.95,
    seed: int = 1,
) -> list[list[dict[str, float | None]]]:
    """Per run, per measured event: the median model speed and the ``level`` prediction
    interval of a measurement (model + reading error + discrepancy), None where the model has
    no such event in most draws."""
    idx = _draw_indices(post, draws, seed)
    rng = np.random.default_rng(seed + 1)
    out = []
    for run in runs:
        preds = np.full((idx.size, len(run.events)), np.nan)
        for j, i in enumerate(idx):
            sp = event_speeds(model, run, post.theta(int(i)))
            preds[j] = [np.nan if v is None else v for v in sp]
        sig = np.array([e.sigma for e in run.events])
        noise = rng.standard_normal(preds.shape) * np.sqrt(
            sig[None, :] ** 2 + post.sigma_event[idx][:, None] ** 2
        )
        rows = []
        a = 50.0 * (1.0 - level)
        for k in range(len(run.events)):
            col = preds[:, k]
            ok = np.isfinite(col)
            if ok.mean() < 0.5:
                rows.append(
                    {"predicted": None, "low": None, "high": None, "produced": float(ok.mean())}
                )
                continue
            meas = col[ok] + noise[ok, k]
            lo, hi = np.percentile(meas, [a, 100.0 - a])
            rows.append(
                {
                    "predicted": float(np.median(col[ok])),
                    "low": float(lo),
                    "high": float(hi),
                    "produced": float(ok.mean()),
                }
            )
        out.append(rows)
    return out


def predict_curves(
    model: StickModel, post: Posterior, runs: list[Run], draws: int = 100, seed: int = 2
) -> list[dict[str, list[float]]]:
    """Per run, along its path: median roll rate and its 95 % band (rad/s) over the draws."""
    idx = _draw_indices(post, draws, seed)
    out = []
    for run in runs:
        rates = np.vstack([roll_rate_along(model, post.theta(int(i)), run.path) for i in idx])
        rates = np.nan_to_num(rates, nan=0.0)
        lo, med, hi = np.percentile(rates, [2.5, 50.0, 97.5], axis=0)
        out.append({"rate": med.tolist(), "rate_low": lo.tolist(), "rate_high": hi.tolist()})
    return out
