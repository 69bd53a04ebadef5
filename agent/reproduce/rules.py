"""Verdicts and the named rules that give them; each rule carries the sentence the report prints, so the
rules stated and the rules applied are the same objects.

A rule is a pure function of a ``Measured`` (our number, its 95 % interval over independent units and
how many units there are) and the paper's value. Numbers are judged by comparing intervals, so that
noise cannot pass a claim: a rule needs at least ``min_units`` independent units (seeds, or per-d
medians for exponents), else "cannot be measured" at this scale; "holds" only when the paper's value
lies in our interval *and* the interval is narrower than the rule's stated width; "does not hold" when
the paper's value lies outside it; otherwise "inconclusive". A wide interval (few seeds, or seeds that
failed) can therefore never make a claim hold.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

RULES_DOC = (
    "Numbers are judged by comparing intervals, so that noise cannot pass a claim: a rule needs a stated "
    'minimum of independent units (seeds, or per-d medians for exponents), else "cannot be measured" at '
    'this scale; "holds" only when the paper\'s value lies in our 95 % interval and the interval is '
    "narrower than the rule's stated width; \"does not hold\" when the paper's value lies outside it; "
    'otherwise "inconclusive". A wide interval (few seeds, or seeds that failed) can never make a claim '
    "hold."
)
"""The principle of every interval rule, as the report states it."""

__all__ = [
    "RULES_DOC",
    "CANNOT",
    "CONFIDENCE",
    "FAILS",
    "HOLDS",
    "INCONCLUSIVE",
    "MIN_SEEDS",
    "MIN_UNITS",
    "PAPER_SCALE_RULE",
    "RULES",
    "VERDICTS",
    "Measured",
    "Rule",
    "judge",
]

VERDICTS = ("holds", "does not hold", "inconclusive", "cannot be measured")
HOLDS, FAILS, INCONCLUSIVE, CANNOT = VERDICTS
CONFIDENCE = 0.95
"""Every interval is a two-sided 95 % interval."""
MIN_SEEDS = 5
"""Fewest seeds a claim about trained agents is judged on (rliable, Agarwal et al. 2021: 3-5 runs give
unreliable interval estimates)."""
MIN_UNITS = 4
"""Fewest independent units (per-d medians) an exponent is fitted on: two residual degrees of freedom."""


@dataclass(frozen=True)
class Measured:
    """What a claim's measurement found: our number(s), the text shown, and what the rule needs."""

    ours: str
    """Our value as shown in the table (with seeds, scale and context)."""
    value: float | None = None
    """Our number compared with the paper's (None for yes/no claims)."""
    ok: bool | None = None
    """For yes/no rules: whether the paper's statement is true of our data."""
    interval: tuple[float, float] | None = None
    """The 95 % interval of ``value`` over independent units (interval rules)."""
    units: int | None = None
    """Independent units behind ``interval`` (seeds, or d values); None where the rule needs none."""
    cannot: str | None = None
    """Why the claim cannot be judged from these files at this scale (None: it can)."""
    why: str = ""
    """What the verdict rests on, beyond the rule's own sentence."""
    extra: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Rule:
    name: str
    text: str
    """The rule as the report states it."""
    check: Callable[[Measured, float | None], str]
    """The verdict of a measurement against the paper's value."""
    min_units: int = 0
    """Fewer independent units than this: "cannot be measured" at this scale."""
    reasons: tuple[tuple[str, str], ...] = ()
    """(verdict, why) stated for a verdict of this rule."""
    unit: str = "seeds"
    """What the independent units are."""

    @property
    def compares_paper(self) -> bool:
        """Whether the rule compares our interval with a paper's number (a claim must give it)."""
        return self.reasons is _INTERVAL_REASONS


def _interval(width: Callable[[float], float]) -> Callable[[Measured, float], str]:
    def check(m: Measured, paper: float) -> str:
        lo, hi = m.interval
        if not lo <= paper <= hi:
            return FAILS
        return HOLDS if hi - lo < width(paper) else INCONCLUSIVE

    return check


def _positive(m: Measured, paper: float | None) -> str:
    lo, hi = m.interval
    return HOLDS if lo > 0 else FAILS if hi < 0 else INCONCLUSIVE


def _yes_no(m: Measured, paper: float | None) -> str:
    return HOLDS if m.ok else FAILS


_INTERVAL_REASONS = (
    (HOLDS, "the paper's value lies inside our 95 % interval, which is narrower than the rule's width"),
    (FAILS, "the paper's value lies outside our 95 % interval"),
    (INCONCLUSIVE, "the paper's value lies inside our 95 % interval, but it is too wide to decide"),
)
_DIFF_REASONS = (
    (HOLDS, "the 95 % interval of the difference lies above 0"),
    (FAILS, "the 95 % interval of the difference lies below 0"),
    (INCONCLUSIVE, "the 95 % interval of the difference contains 0"),
)
_IN = "holds when the paper's value lies in our 95 % bootstrap interval (over seeds) of the mean and the "
_OUT = "; does not hold when it lies outside; otherwise inconclusive"
_SEEDS = f"; needs >= {MIN_SEEDS} seeds"

RULES = {
    r.name: r
    for r in (
        Rule(
            "mean",
            _IN + "interval is narrower than 20 % of |paper|" + _OUT + _SEEDS,
            _interval(lambda p: 0.2 * abs(p)),
            MIN_SEEDS,
            _INTERVAL_REASONS,
        ),
        Rule(
            "spread",
            "a spread (std): "
            + _IN
            + "interval is narrower than 30 % of the paper's value"
            + _OUT
            + _SEEDS
            + ". Applied to the within-run reading (mean over seeds of each run's std over its final "
            "80 episodes, the reading of the paper's +-); the pooled std is shown beside it",
            _interval(lambda p: 0.3 * abs(p)),
            MIN_SEEDS,
            _INTERVAL_REASONS,
        ),
        Rule(
            "rate",
            "a rate: " + _IN + "interval is narrower than 0.10" + _OUT + _SEEDS,
            _interval(lambda p: 0.10),
            MIN_SEEDS,
            _INTERVAL_REASONS,
        ),
        Rule(
            "kl",
            "a KL divergence: "
            + _IN
            + "interval is narrower than 30 % of the paper's value"
            + _OUT
            + _SEEDS
            + " (per-seed KL of the final-80 visitation; rho* at the stated beta, the other "
            "beta shown beside it)",
            _interval(lambda p: 0.3 * abs(p)),
            MIN_SEEDS,
            _INTERVAL_REASONS,
        ),
        Rule(
            "relative",
            "a relative improvement: holds when the paper's value lies in our 95 % bootstrap "
            "interval of the ratio of means minus 1 (seeds resampled within each agent) and the interval is "
            "narrower than 0.20" + _OUT + _SEEDS,
            _interval(lambda p: 0.2),
            MIN_SEEDS,
            _INTERVAL_REASONS,
        ),
        Rule(
            "greater",
            "a comparison (A > B, or a sign): holds when the 95 % bootstrap interval of the "
            "difference of means (seeds resampled within each agent) lies above 0, does not hold when it "
            "lies below 0, otherwise inconclusive" + _SEEDS + " per agent",
            _positive,
            MIN_SEEDS,
            _DIFF_REASONS,
        ),
        Rule(
            "exponent",
            "a fitted exponent: holds when the paper's value lies in the 95 % interval of the "
            "fit of log t on log d over the per-d medians (the independent units; the timed repeats at one "
            "d are not independent) and the interval is narrower than 0.41, the gap between the paper's two "
            "exponents (0.76 - 0.35), so it can tell them apart" + _OUT + f"; needs >= {MIN_UNITS} values "
            "of d",
            _interval(lambda p: 0.41),
            MIN_UNITS,
            _INTERVAL_REASONS,
            "values of d",
        ),
        Rule(
            "predicate_seeds",
            "a yes/no statement about trained agents: holds when it is true of our data "
            "(the test is in the row's why), else does not hold" + _SEEDS,
            _yes_no,
            MIN_SEEDS,
        ),
        Rule(
            "predicate",
            "a yes/no statement that does not depend on seeds (a deterministic study, an "
            "analytic bound, a property of every seed): holds when it is true of our data (the test is in "
            "the row's why), else does not hold",
            _yes_no,
        ),
    )
}
"""Every rule a claim may name."""

PAPER_SCALE_RULE = (
    "a claim about a *trained* agent (Table 1, learning curves, visitation) needs the paper's scale, >= 400 "
    'episodes for that agent; below it the verdict is "cannot be measured" and our number is shown anyway. '
    "Random does not learn, so its Table 1 row is judged at any scale with >= 80 episodes. Claims whose "
    "outcome does not depend on training length (sigma overflow of the paper's equations, sigma^2 -> D, "
    "entropy bounds) are judged at any scale"
)
"""The scale rule, stated in the report before the other rules."""


def judge(rule: str, m: Measured, paper: float | None) -> tuple[str, str]:
    """``(verdict, reason)`` of ``m`` against ``paper`` under the rule named ``rule``."""
    r = RULES[rule]
    if m.cannot is not None:
        return CANNOT, m.cannot
    if r.min_units and (m.units is None or m.units < r.min_units):
        return (
            CANNOT,
            f"{m.units or 0} {r.unit} at this scale; the rule needs >= {r.min_units}",
        )
    if m.interval is not None and not all(math.isfinite(x) for x in m.interval):
        return CANNOT, "our interval is not finite"
    verdict = r.check(m, paper)
    return verdict, dict(r.reasons).get(verdict, "")
