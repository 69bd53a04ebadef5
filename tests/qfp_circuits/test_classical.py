"""Tests for qfp_circuits/classical.py (thm:complexity Part 1 baselines)."""

import math

import numpy as np
import pytest

from qfp_circuits.estimators.classical import ExactSum, MonteCarlo, Quadrature, QuasiMonteCarlo
from qfp_circuits.estimators.results import AmplitudeResult, Cost
from qfp_circuits.physics.problem import PAPER_POTENTIAL, FPProblem
from qfp_circuits.rng import as_generator


@pytest.fixture(scope="module")
def paper():
    return FPProblem.paper()


def test_monte_carlo_unbiased(paper):
    estimates = np.array([MonteCarlo(100).estimate(paper, seed).estimate for seed in range(400)])
    se_of_mean = paper.p.std() / math.sqrt(100 * 400)
    assert abs(estimates.mean() - paper.amplitude) < 4 * se_of_mean


def test_monte_carlo_error_shrinks_like_inverse_sqrt(paper):
    def rmse(k):
        errs = [MonteCarlo(k).estimate(paper, seed).estimate - paper.amplitude for seed in range(200)]
        return math.sqrt(np.mean(np.square(errs)))

    ratio = rmse(100) / rmse(6400)  # 1/sqrt(k) predicts 8
    assert 6 < ratio < 10.5
    assert rmse(100) == pytest.approx(paper.p.std() / 10, rel=0.2)


def test_monte_carlo_ci_coverage(paper):
    hits = 0
    for seed in range(300):
        lo, hi = MonteCarlo(400).estimate(paper, seed).confidence_interval
        hits += lo <= paper.amplitude <= hi
    assert 0.90 < hits / 300 <= 0.99
    assert MonteCarlo(1).estimate(paper, 0).confidence_interval is None


@pytest.mark.parametrize("method", [MonteCarlo(50), QuasiMonteCarlo(50, replicates=3)])
def test_same_seed_same_result(paper, method):
    first = method.estimate(paper, 123)
    assert first == method.estimate(paper, 123)
    assert first == method.estimate(paper, np.random.default_rng(123))
    assert first.estimate != method.estimate(paper, 124).estimate


def test_qmc_beats_mc_at_equal_samples():
    # N = 1024 and 64 samples per run, so QMC is not trivially exact (it would be for samples >= N1).
    problem = FPProblem(PAPER_POTENTIAL, 0.3, (-3, 3), 10)
    mc = [MonteCarlo(64).estimate(problem, s).estimate - problem.amplitude for s in range(100)]
    qmc_ = [QuasiMonteCarlo(64).estimate(problem, s).estimate - problem.amplitude for s in range(100)]
    assert math.sqrt(np.mean(np.square(qmc_))) < 0.5 * math.sqrt(np.mean(np.square(mc)))


def test_qmc_unbiased_in_two_dimensions():
    problem = FPProblem("(x1**2-1)**2 + 0.5*x2**2", 0.5, (-2, 2), 5, dim=2)
    estimates = [QuasiMonteCarlo(100).estimate(problem, s).estimate for s in range(200)]  # not a power of 2
    spread = np.std(estimates) / math.sqrt(200)
    assert abs(np.mean(estimates) - problem.amplitude) < 4 * spread + 1e-12


def test_qmc_replicates_interval_and_cost(paper):
    result = QuasiMonteCarlo(32, replicates=8).estimate(paper, 0)
    lo, hi = result.confidence_interval
    assert lo < result.estimate < hi
    assert result.cost.potential_evaluations == result.cost.oracle_queries == 256
    assert QuasiMonteCarlo(32).estimate(paper, 0).confidence_interval is None
    with pytest.raises(ValueError, match="replicates=2 needs scrambled=True"):
        QuasiMonteCarlo(32, scrambled=False, replicates=2)


def test_quadrature_full_grid_equals_exact(paper):
    full = Quadrature(128).estimate(paper)
    exact = ExactSum().estimate(paper)
    assert full.estimate == pytest.approx(exact.estimate, rel=1e-13)
    assert exact.estimate == paper.amplitude
    assert exact.Z_estimate == pytest.approx(paper.Z_exact, rel=1e-13)
    assert full.cost == exact.cost == Cost(128, 0, 0, 128)
    problem2 = FPProblem("x1**2 + x2", 1.0, (0, 1), 3, dim=2)
    assert Quadrature(8).estimate(problem2).estimate == pytest.approx(problem2.amplitude, rel=1e-13)
    assert Quadrature(4).estimate(problem2).cost.potential_evaluations == 16


def test_quadrature_converges(paper):
    # measured: error 3.2e-2 (8 points), 1.4e-3 (16), 2.1e-4 (32), 4e-8 (65)
    errors = [abs(Quadrature(k).estimate(paper).estimate - paper.amplitude) for k in (8, 16, 32, 65)]
    assert errors == sorted(errors, reverse=True)
    assert errors[-1] < 1e-6


@pytest.mark.parametrize(
    ("factory", "match"),
    [
        (lambda: MonteCarlo(0), "samples must be an int >= 1, got 0"),
        (lambda: MonteCarlo(2.0), "got 2.0"),
        (lambda: QuasiMonteCarlo(0), "samples .* got 0"),
        (lambda: QuasiMonteCarlo(8, replicates=0), "replicates .* got 0"),
        (lambda: Quadrature(1), "points must be an int >= 2, got 1"),
        (lambda: Quadrature(129).estimate(FPProblem.paper()), "points must be <= N1 .* got 129"),
        (lambda: as_generator(None), "got None"),
        (lambda: as_generator(-1), "got -1"),
        (lambda: Cost(-1, 0, 0, 0), "oracle_queries .* got -1"),
    ],
)
def test_bad_parameters_name_the_value(factory, match):
    with pytest.raises(ValueError, match=match):
        factory()


def test_result_is_frozen_and_details_read_only(paper):
    result = MonteCarlo(10).estimate(paper, 0)
    assert isinstance(result, AmplitudeResult)
    with pytest.raises(AttributeError):
        result.estimate = 0.0
    with pytest.raises(TypeError):
        result.details["samples"] = 3
    assert result.cost == Cost(oracle_queries=10, grover_applications=0, shots=0, potential_evaluations=10)
