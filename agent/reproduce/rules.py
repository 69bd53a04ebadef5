"""Verdicts and the named tolerance rules that give them; each rule carries the sentence the report
prints, so the rules stated and the rules applied are the same objects.

A rule is a pure function of the measured value(s) and the paper's value, returning ``(verdict, why)``.
Rules that compare a number with the paper's take a ``Measured`` with ``value`` (ours) and, where the
rule needs it, ``se`` (standard error over seeds) or ``interval`` (low, high). ``PREDICATE`` judges a
yes/no outcome that the claim's measurement computes itself (for example "QuantFPFlow is best").
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

__all__ = [
    "CANNOT",
    "FAILS",
    "HOLDS",
    "PAPER_SCALE_RULE",
    "RULES",
    "VERDICTS",
    "Measured",
    "Rule",
    "judge",
]

VERDICTS = ("holds", "does not hold", "cannot be measured")
HOLDS, FAILS, CANNOT = VERDICTS


@dataclass(frozen=True)
class Measured:
    """What a claim's measurement found: our number(s), the text shown, and what the rule needs."""

    ours: str
    """Our value as shown in the table (with seeds, scale and context)."""
    value: float | None = None
    """Our number compared with the paper's (None for yes/no claims)."""
    ok: bool | None = None
    """For ``PREDICATE`` claims: whether the paper's statement is true of our data."""
    se: float = 0.0
    """Standard error over seeds of ``value`` (0 with one seed)."""
    interval: tuple[float, float] | None = None
    """A 95 % interval of ``value`` (exponent fits)."""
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
    check: Callable[[Measured, float | None], bool | str]
    """True: holds; False: does not hold; a string: cannot be measured, for that reason."""


def _mean(m: Measured, paper: float) -> bool:
    return abs(m.value - paper) <= max(2 * m.se, 0.05 * abs(paper))


def _rel(tol: float, se_too: bool = False) -> Callable[[Measured, float], bool]:
    def check(m: Measured, paper: float) -> bool:
        return abs(m.value - paper) <= tol * abs(paper) or (se_too and abs(m.value - paper) <= 2 * m.se)

    return check


def _rate(m: Measured, paper: float) -> bool:
    return abs(m.value - paper) <= max(2 * m.se, 0.02)


def _exponent(m: Measured, paper: float) -> bool | str:
    lo, hi = m.interval
    if not lo <= paper <= hi:
        return False
    return True if hi - lo < 1 else "95 % interval too wide to decide"


RULES = {
    r.name: r
    for r in (
        Rule("mean", "a mean holds when |ours - paper| <= max(2 SE over seeds, 5 % of |paper|)", _mean),
        Rule("spread", "a spread (std) within 25 %", _rel(0.25)),
        Rule(
            "peak", "a peak or a sample efficiency within 15 % (or within 2 SE over seeds)", _rel(0.15, True)
        ),
        Rule("rate", "a rate within max(2 SE, 0.02)", _rate),
        Rule("rel25", "within 25 % of the paper's value", _rel(0.25)),
        Rule(
            "exponent",
            'fitted exponents: "does not hold" when the paper\'s value is outside our 95 % interval; '
            "inside it, "
            '"holds" if the interval is narrower than 1, else "cannot be measured" (too noisy to tell)',
            _exponent,
        ),
        Rule(
            "predicate",
            "a yes/no statement holds when it is true of our data (the test is in the row's why)",
            lambda m, paper: bool(m.ok),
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
"""The scale rule, stated in the report before the tolerance rules."""


def judge(rule: str, m: Measured, paper: float | None) -> tuple[str, str]:
    """``(verdict, reason)`` of ``m`` against ``paper`` under the rule named ``rule``."""
    if m.cannot is not None:
        return CANNOT, m.cannot
    if m.value is not None and not math.isfinite(m.value) and rule != "predicate":
        return CANNOT, "our value is not finite"
    res = RULES[rule].check(m, paper)
    if isinstance(res, str):
        return CANNOT, res
    return (HOLDS if res else FAILS), ""
