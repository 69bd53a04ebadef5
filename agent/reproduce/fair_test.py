"""The fair test of the paper's idea, decided: does the FP bonus help SAC escape the local optimum?

The outcome of a seed is its final-80-episode global-optimum rate G from the deceptive start (the start
that tests escaping the local optimum). Arms, trained on the same seeds 0..N-1 (paired by seed):
``sac`` (SAC on r), ``sac-fp`` (SAC on r + alpha log(1/rho*(x_1)), eq. (bonus)) and the control
``sac-fp-mirror`` (the same bonus with rho* mirrored, x_1 -> -x_1: the same magnitude, alpha and shape,
in the wrong place), on seeds 0..M-1.

The decision rule (:data:`RULE`, :func:`decide`) and the number of seeds (:func:`power_analysis`) were
fixed from the 10-seed pilot before any further seed ran; the commit that states them precedes the
runs (docs/fair_test.md). Nothing here reads a result to choose a rule.

* The primary statistic is the mean paired difference Delta = mean_i (G_fp,i - G_sac,i) with its
  two-sided 95 % Student-t interval over the N pairs (its coverage at N, simulated from the pilot's
  paired differences, is reported beside it: :func:`t_coverage`).
* "helps" when the interval lies above 0; "does not help" when it lies below the smallest effect of
  interest ``RULE.margin`` (0.10 of the global rate: a bonus that moves fewer than one seed in ten into
  the global well is no practical help); "inconclusive" otherwise.
* The control tells "the Fokker-Planck density helps" (sac-fp above the mirror, paired interval above
  0) from "any bonus of this size helps" (the mirror above SAC as well, sac-fp not above the mirror).
* Reported, not decided on: each arm's IQM with its stratified-bootstrap interval, rliable's
  probability of improvement P(G_fp > G_sac) + P(=)/2 with a bootstrap interval, the sign test.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy import stats

from agent.common.metrics import Rng, iqm, resampled_t_intervals, stratified_bootstrap_ci
from qfp_circuits.rng import as_generator

__all__ = ["ARMS", "PILOT_SEEDS", "RULE", "FairTestRule", "decide", "fair_test_data", "global_rates",
           "paired_interval", "power_analysis", "probability_of_improvement", "report_lines", "t_coverage",
           "verdict"]


@dataclass(frozen=True)
class FairTestRule:
    """The fair test's decision rule, stated before its seeds ran."""

    confidence: float = 0.95
    """Two-sided confidence of every interval."""
    margin: float = 0.10
    """Smallest effect of interest on the global-optimum rate (absolute, in [0, 1])."""
    power_target: float = 0.80
    """Power asked of the seed count, at the pilot's effect."""
    min_seeds: int = 30
    """At least this many paired seeds per arm (the issue's floor)."""
    max_seeds: int = 50
    """At most this many (if the power analysis asks for more, run this many and state the power)."""
    control_seeds: int = 10
    """Seeds of the mirrored-density control."""
    power_reps: int = 4000
    """Simulated experiments per candidate seed count."""


RULE = FairTestRule()

TIE_TOLERANCE = 1e-9
"""Two rates closer than this are a tie (wins / ties / losses, the sign test, the probability of
improvement): a final-80 rate is a count over 16,000 steps (resolution 6.25e-5), and two equal counts
averaged in different orders differ by round-off (1e-16), which a strict comparison took for a win."""


def paired_interval(diffs, confidence: float = RULE.confidence) -> tuple[float, float, float]:
    """(mean, low, high): the Student-t interval of the mean of paired differences."""
    d = np.asarray(diffs, dtype=np.float64)
    if d.ndim != 1 or d.size < 2:
        raise ValueError(f"need at least 2 paired differences, but got {d.size}")
    if not 0 < confidence < 1:
        raise ValueError(f"confidence must be in (0, 1), but is {confidence!r}")
    mean, sem = float(d.mean()), float(d.std(ddof=1) / np.sqrt(d.size))
    half = float(stats.t.ppf(0.5 + confidence / 2, d.size - 1) * sem)
    return mean, mean - half, mean + half


def verdict(low: float, high: float, margin: float = RULE.margin) -> str:
    """"helps" (interval above 0), "does not help" (interval below ``margin``) or "inconclusive"."""
    if low > 0:
        return "helps"
    if high < margin:
        return "does not help"
    return "inconclusive"


def _simulated_intervals(diffs: np.ndarray, n: int, reps: int, confidence: float, gen) -> np.ndarray:
    """(reps, 2): low and high of the t interval of ``reps`` experiments of ``n`` pairs resampled from
    ``diffs`` (``agent.common.metrics.resampled_t_intervals``)."""
    _, low, high = resampled_t_intervals(diffs, n, reps, gen, confidence)
    return np.stack([low, high], axis=1)


def t_coverage(diffs, n: int, rng: Rng, reps: int = RULE.power_reps,
               confidence: float = RULE.confidence) -> float:
    """How often the t interval of ``n`` pairs drawn from the empirical distribution of ``diffs`` covers
    that distribution's mean (the coverage check of the interval at the seed count used)."""
    d = np.asarray(diffs, dtype=np.float64)
    iv = _simulated_intervals(d, int(n), int(reps), confidence, as_generator(rng))
    true = d.mean()
    return float(np.mean((iv[:, 0] <= true) & (true <= iv[:, 1])))


def power_analysis(diffs, rng: Rng, rule: FairTestRule = RULE) -> dict:
    """The seed count N from the pilot's paired differences ``diffs``: for each N in
    ``rule.min_seeds..rule.max_seeds``, the share of ``rule.power_reps`` experiments (N pairs drawn with
    replacement from the pilot) whose interval lies above 0 (power to find "helps" at the pilot's
    effect); N is the smallest with power >= ``rule.power_target``, at least ``min_seeds``, at most
    ``max_seeds`` (then the power at ``max_seeds`` is stated). Also the power at half the pilot's effect
    (the pilot's differences shrunk towards 0 by half their mean: a winner's-curse check) and the normal
    approximation's N."""
    d = np.asarray(diffs, dtype=np.float64)
    if d.ndim != 1 or d.size < 2:
        raise ValueError(f"need at least 2 pilot differences, but got {d.size}")
    gen = as_generator(rng)
    half = d - d.mean() / 2
    power, power_half, coverage = {}, {}, {}
    for n in range(rule.min_seeds, rule.max_seeds + 1):
        power[n] = float(np.mean(_simulated_intervals(d, n, rule.power_reps, rule.confidence, gen)[:, 0] > 0))
        power_half[n] = float(np.mean(
            _simulated_intervals(half, n, rule.power_reps, rule.confidence, gen)[:, 0] > 0))
    enough = [n for n, p in power.items() if p >= rule.power_target]
    n_seeds = enough[0] if enough else rule.max_seeds
    coverage = t_coverage(d, n_seeds, gen, rule.power_reps, rule.confidence)
    z = stats.norm.ppf(0.5 + rule.confidence / 2) + stats.norm.ppf(rule.power_target)
    sd, mean = float(d.std(ddof=1)), float(d.mean())
    return {
        "pilot_pairs": int(d.size),
        "pilot_mean_difference": mean,
        "pilot_sd_difference": sd,
        "normal_approximation_n": float((z * sd / mean) ** 2) if mean > 0 else None,
        "n_seeds": int(n_seeds),
        "power_at_n": power[n_seeds],
        "power_at_n_half_effect": power_half[n_seeds],
        "t_coverage_at_n": coverage,
        "power_by_n": {str(k): v for k, v in power.items()},
        "power_half_effect_by_n": {str(k): v for k, v in power_half.items()},
        "rule": asdict(rule),
    }


def probability_of_improvement(x, y, rng: Rng, reps: int = 2000,
                               confidence: float = RULE.confidence) -> tuple[float, float, float]:
    """rliable's P(X > Y) + P(X = Y) / 2 over the runs of two arms (Agarwal et al. 2021, Sec. 4), with a
    percentile bootstrap interval (each arm resampled on its own): (point, low, high)."""
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    if x.size == 0 or y.size == 0:
        raise ValueError("both arms need at least one run")

    def poi(a, b):
        gap = a[:, None] - b[None, :]
        return float(np.mean((gap > TIE_TOLERANCE) + 0.5 * (np.abs(gap) <= TIE_TOLERANCE)))

    gen = as_generator(rng)
    boot = [poi(x[gen.integers(0, x.size, x.size)], y[gen.integers(0, y.size, y.size)]) for _ in range(reps)]
    tail = 100 * (1 - confidence) / 2
    low, high = np.percentile(boot, [tail, 100 - tail])
    return poi(x, y), float(low), float(high)


def _arm(values, rng) -> dict:
    point, low, high = stratified_bootstrap_ci(np.asarray(values, dtype=np.float64), iqm, rng=rng)
    return {"n_seeds": len(values), "iqm": point, "iqm_ci": [low, high], "mean": float(np.mean(values))}


def _compare(a: dict[int, float], b: dict[int, float], rule: FairTestRule, gen) -> dict:
    """The paired comparison of arm a against arm b on the seeds both have."""
    seeds = sorted(set(a) & set(b))
    if len(seeds) < 2:
        return {"paired_seeds": seeds, "verdict": "cannot be measured",
                "reason": f"{len(seeds)} paired seeds (at least 2 needed)"}
    d = np.array([a[s] - b[s] for s in seeds])
    mean, low, high = paired_interval(d, rule.confidence)
    poi = probability_of_improvement([a[s] for s in seeds], [b[s] for s in seeds], gen)
    wins, losses = int((d > TIE_TOLERANCE).sum()), int((d < -TIE_TOLERANCE).sum())
    sign_p = float(stats.binomtest(wins, wins + losses).pvalue) if wins + losses else 1.0
    return {"paired_seeds": seeds, "mean_difference": mean, "difference_ci": [low, high],
            "verdict": verdict(low, high, rule.margin), "probability_of_improvement": poi[0],
            "probability_of_improvement_ci": [poi[1], poi[2]], "sign_test_p": sign_p,
            "wins_ties_losses": [wins, d.size - wins - losses, losses]}


def decide(sac: dict[int, float], sac_fp: dict[int, float], mirror: dict[int, float],
           planned_seeds: int, rule: FairTestRule = RULE, rng: Rng = 0) -> dict:
    """The fair test from per-seed deceptive-start global rates (seed -> G) of the three arms.

    ``verdict``: "the FP density helps" (sac-fp above SAC and above the mirror), "a bonus of this size
    helps, not the FP density" (sac-fp and the mirror above SAC, sac-fp not above the mirror), "the FP
    bonus helps; whether the density matters is inconclusive", "does not help", "inconclusive", or
    "not decided yet" while fewer than ``planned_seeds`` pairs (or ``rule.control_seeds`` control
    seeds) have ended: the interim comparison is reported then, never a verdict."""
    # One bootstrap stream per comparison and per arm, drawn from ``rng`` by position: an interval
    # then depends only on its own seeds, not on how many draws the comparisons before it made (a
    # shared stream moved the control's intervals whenever the primary arms gained a seed).
    streams = [np.random.default_rng(int(s))
               for s in as_generator(rng).integers(0, 2**63 - 1, size=6, dtype=np.int64)]
    primary = _compare(sac_fp, sac, rule, streams[0])
    control = _compare(sac_fp, mirror, rule, streams[1])
    mirror_vs_sac = _compare(mirror, sac, rule, streams[2])
    pairs = len(primary["paired_seeds"])
    arms = (("sac", sac), ("sac-fp", sac_fp), ("sac-fp-mirror", mirror))
    out = {
        "planned_pairs": int(planned_seeds), "pairs": pairs, "control_seeds": len(mirror),
        "arms": {name: _arm(list(v.values()), stream) if v else None
                 for (name, v), stream in zip(arms, streams[3:])},
        "sac-fp_vs_sac": primary, "sac-fp_vs_mirror": control, "mirror_vs_sac": mirror_vs_sac,
        "rule": asdict(rule),
    }
    if pairs < planned_seeds or len(mirror) < rule.control_seeds:
        out["verdict"] = "not decided yet"
        out["reason"] = (f"{pairs} of {planned_seeds} pairs and {len(mirror)} of {rule.control_seeds} "
                         "control seeds have ended")
        return out
    p = primary["verdict"]
    if p == "helps":
        c, m = control["verdict"], mirror_vs_sac["verdict"]
        if c == "helps":
            out["verdict"] = "the FP density helps"
        elif m == "helps":
            out["verdict"] = "a bonus of this size helps, not the FP density"
        else:
            out["verdict"] = "the FP bonus helps; whether the density matters is inconclusive"
    else:
        out["verdict"] = p
    return out


ARMS = {"sac": "sac-deceptive", "sac-fp": "sac-fp-deceptive", "sac-fp-mirror": "sac-fp-mirror-deceptive"}
"""Arm -> run directory (deceptive start)."""
PILOT_SEEDS = tuple(range(10))
"""The pilot the power analysis read: seeds 0-9 of sac and sac-fp (trained before the rule was stated)."""


def global_rates(run) -> dict[int, float]:
    """Seed -> final-80 global-optimum rate of the seeds of ``run`` (a ``RunData``) that ended."""
    if run is None:
        return {}
    per = run.summary.get("per_seed", {})
    return {int(s): float(v["table1_metrics"]["global_rate"]) for s, v in per.items()
            if "table1_metrics" in v and "global_rate" in v["table1_metrics"]}


def fair_test_data(runs, planned_seeds: int, rng: Rng = 0) -> dict:
    """The fair test from the reproduction's runs (``RunData`` of the three arms, deceptive start): the
    power analysis of the pilot and :func:`decide` ({} when the scale plans no fair test)."""
    if planned_seeds <= 0:
        return {}
    by_key = {r.key: r for r in runs}
    rates = {arm: global_rates(by_key.get(key)) for arm, key in ARMS.items()}
    pilot = [rates["sac-fp"][s] - rates["sac"][s] for s in PILOT_SEEDS
             if s in rates["sac-fp"] and s in rates["sac"]]
    out = {"power_analysis": power_analysis(pilot, rng) if len(pilot) == len(PILOT_SEEDS) else None,
           **decide(rates["sac"], rates["sac-fp"], rates["sac-fp-mirror"], planned_seeds, rng=rng)}
    out["per_seed"] = {arm: {str(s): v for s, v in sorted(r.items())} for arm, r in rates.items()}
    return out


def report_lines(data: dict) -> list[str]:
    """The report's section on the fair test (nothing when the scale plans none)."""
    if not data:
        return []
    p = data.get("power_analysis")

    def comp(name: str) -> str:
        c = data[name]
        if "difference_ci" not in c:
            return f"{c['verdict']} ({c.get('reason', '')})"
        lo, hi = c["difference_ci"]
        w, t, lo_n = c["wins_ties_losses"]
        poi_lo, poi_hi = c["probability_of_improvement_ci"]
        return (f"mean paired difference {c['mean_difference']:.3f} [{lo:.3f}, {hi:.3f}] over "
                f"{len(c['paired_seeds'])} seeds (wins / ties / losses {w} / {t} / {lo_n}; sign test p = "
                f"{c['sign_test_p']:.3g}); probability of improvement {c['probability_of_improvement']:.3f} "
                f"[{poi_lo:.3f}, {poi_hi:.3f}]: "
                f"**{c['verdict']}**")

    lines = ["", "## The fair test: does the FP bonus help SAC escape the local optimum?", "",
             "Stated before its seeds ran (docs/fair_test.md, agent/reproduce/fair_test.py): the final-80 "
             "global-optimum rate from the deceptive start, sac and sac-fp paired by seed, the Student-t "
             f"interval of the mean paired difference, margin {data['rule']['margin']:g}; the control "
             "`sac-fp-mirror` (rho* mirrored, x_1 -> -x_1).", ""]
    if p:
        lines.append(f"- Power analysis of the pilot (seeds 0-9): N = {p['n_seeds']} paired seeds, power "
                     f"{p['power_at_n']:.3f} at the pilot's effect ({p['pilot_mean_difference']:.3f}), "
                     f"{p['power_at_n_half_effect']:.3f} at half of it; the t interval's simulated coverage "
                     f"at N: {p['t_coverage_at_n']:.3f}")
    for arm, a in data["arms"].items():
        if a:
            lines.append(f"- `{arm}`: {a['n_seeds']} seeds ended, IQM {a['iqm']:.3f} [{a['iqm_ci'][0]:.3f}, "
                         f"{a['iqm_ci'][1]:.3f}], mean {a['mean']:.3f}")
    lines += [f"- sac-fp vs sac: {comp('sac-fp_vs_sac')}",
              f"- sac-fp vs the mirrored control: {comp('sac-fp_vs_mirror')}",
              f"- the mirrored control vs sac: {comp('mirror_vs_sac')}",
              f"- **Verdict: {data['verdict']}**" + (f" ({data['reason']})" if data.get("reason") else "")]
    return lines
