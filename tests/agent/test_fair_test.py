"""The fair test's rule (agent.reproduce.fair_test) on synthetic data whose answer is known, its power
analysis and coverage check, and the mirrored-density control (BonusConfig.mirror)."""

import numpy as np
import pytest

from agent.bonus_reward import FPBonus
from agent.common.bonus import BonusConfig
from agent.reproduce.fair_test import (
    RULE,
    decide,
    paired_interval,
    power_analysis,
    probability_of_improvement,
    t_coverage,
    verdict,
)


def test_paired_interval_is_students_t():
    d = np.array([0.1, 0.3, 0.2, 0.4])
    mean, low, high = paired_interval(d)
    half = 3.182446305284263 * d.std(ddof=1) / 2  # t_{0.975, 3}
    assert mean == pytest.approx(0.25)
    assert (low, high) == pytest.approx((0.25 - half, 0.25 + half))


@pytest.mark.parametrize("low, high, expected", [(0.01, 0.5, "helps"), (-0.2, 0.09, "does not help"),
                                                 (-0.05, 0.2, "inconclusive"), (-0.3, -0.1, "does not help")])
def test_verdict_bands(low, high, expected):
    assert verdict(low, high) == expected


def _arms(rng, n, effect, mirror_effect=0.0):
    base = rng.uniform(0, 0.3, n)
    sac = {s: float(v) for s, v in enumerate(base)}
    fp = {s: float(v + effect + rng.normal(0, 0.05)) for s, v in enumerate(base)}
    mirror = {s: float(v + mirror_effect + rng.normal(0, 0.05)) for s, v in enumerate(base[:10])}
    return sac, fp, mirror


@pytest.mark.slow
def test_decide_known_answers():
    rng = np.random.default_rng(1)
    assert decide(*_arms(rng, 30, 0.5), planned_seeds=30)["verdict"] == "the FP density helps"
    assert decide(*_arms(rng, 30, 0.5, 0.5), planned_seeds=30)["verdict"] == \
        "a bonus of this size helps, not the FP density"
    assert decide(*_arms(rng, 30, 0.0), planned_seeds=30)["verdict"] == "does not help"
    # noise alone, few seeds and large spread: inconclusive
    rng = np.random.default_rng(2)
    sac = {s: float(v) for s, v in enumerate(rng.uniform(0, 1, 10))}
    fp = {s: float(v) for s, v in enumerate(rng.uniform(0, 1, 10))}
    out = decide(sac, fp, dict(fp), planned_seeds=10)
    low, high = out["sac-fp_vs_sac"]["difference_ci"]
    assert low < 0 < RULE.margin < high and out["verdict"] == "inconclusive"


@pytest.mark.slow
def test_no_verdict_before_every_seed_ended():
    sac, fp, mirror = _arms(np.random.default_rng(2), 12, 0.5)
    out = decide(sac, fp, mirror, planned_seeds=30)
    assert out["verdict"] == "not decided yet" and "12 of 30 pairs" in out["reason"]
    assert out["sac-fp_vs_sac"]["verdict"] == "helps"  # the interim comparison is still reported


@pytest.mark.slow
def test_intervals_depend_only_on_their_own_seeds():
    # the control's comparison and arm were moved when the primary arms gained a seed (one shared
    # bootstrap stream); each comparison and arm now draws from its own
    sac, fp, mirror = _arms(np.random.default_rng(3), 30, 0.5)
    mirror = {s: mirror[s] for s in range(10)}
    before = decide(sac, fp, mirror, planned_seeds=30)
    after = decide({**sac, 30: 0.0}, {**fp, 30: 1.0}, mirror, planned_seeds=30)
    assert after["sac-fp_vs_sac"]["paired_seeds"][-1] == 30
    for key in ("sac-fp_vs_mirror", "mirror_vs_sac"):
        assert after[key]["probability_of_improvement_ci"] == before[key]["probability_of_improvement_ci"]
    assert after["arms"]["sac-fp-mirror"]["iqm_ci"] == before["arms"]["sac-fp-mirror"]["iqm_ci"]
    assert after["arms"]["sac"]["iqm_ci"] != before["arms"]["sac"]["iqm_ci"]
    assert decide(sac, fp, mirror, planned_seeds=30, rng=0) == before  # still seeded


def test_round_off_is_a_tie():
    # seed 28's 0.916 in both arms: the same count summed in two orders, one ulp apart
    b = 0.916
    a = float(np.nextafter(b, 1.0))
    assert a > b
    sac = {0: b, 1: 0.0, 2: 0.5, 3: 0.2}
    fp = {0: a, 1: 0.9, 2: 0.5 + 6.25e-5, 3: 0.1}
    out = decide(sac, fp, dict(fp), planned_seeds=4)["sac-fp_vs_sac"]
    assert out["wins_ties_losses"] == [2, 1, 1]  # one step in 16,000 still counts
    assert probability_of_improvement([a], [b], rng=0)[0] == 0.5
    assert probability_of_improvement([0.5 + 6.25e-5], [0.5], rng=0)[0] == 1.0


def test_power_analysis_floor_and_ceiling():
    strong = power_analysis([0.5, 0.6, 0.4, 0.55, 0.45], rng=0)
    assert strong["n_seeds"] == RULE.min_seeds and strong["power_at_n"] == 1.0
    weak = power_analysis([0.05, -0.3, 0.4, -0.2, 0.1, 0.0], rng=0)
    assert weak["n_seeds"] == RULE.max_seeds and weak["power_at_n"] < RULE.power_target
    assert power_analysis([0.5, 0.6, 0.4, 0.55, 0.45], rng=0) == strong  # seeded


def test_t_coverage_near_nominal_for_normal_data():
    d = np.random.default_rng(3).normal(0.2, 0.3, 2000)
    assert t_coverage(d, 30, rng=0) == pytest.approx(0.95, abs=0.015)


def test_probability_of_improvement():
    point, low, high = probability_of_improvement([1, 1, 1], [0, 0, 0], rng=0)
    assert (point, low, high) == (1.0, 1.0, 1.0)
    assert probability_of_improvement([1, 0], [1, 0], rng=0)[0] == 0.5


def test_mirror_bonus_is_the_reflected_bonus():
    plain = FPBonus(BonusConfig(backend="exact"), 0)
    mirrored = FPBonus(BonusConfig(backend="exact", mirror=True), 0)
    plain.refresh(), mirrored.refresh()
    np.testing.assert_array_equal(mirrored.grid, plain.grid[::-1])
    assert not np.allclose(mirrored.grid, plain.grid)  # the paper's V is not symmetric: the control differs
    with pytest.raises(ValueError, match="symmetric about 0"):
        BonusConfig(mirror=True, fp_domain=(-3.0, 2.0))
