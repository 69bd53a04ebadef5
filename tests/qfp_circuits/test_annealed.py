"""Tests for qfp_circuits/annealed.py (Algorithm 1, alg:qae) and qfp_circuits/divergence.py."""

import math

import numpy as np
import pytest

from qfp_circuits.physics.annealed import annealed_density, annealed_knob_study, annealed_qae, run_annealed
from qfp_circuits.physics.divergence import kl_divergence, mse, total_variation
from qfp_circuits.physics.problem import FPProblem


def literal_algorithm_1(V, beta):
    """Algorithm 1 line by line with plain Python floats and lists (no numpy)."""
    n = len(V)
    rho_acc = [0.0] * n
    betas = [0.3 * beta + i * (beta - 0.3 * beta) / 5 for i in range(6)]
    for beta_i in betas:
        a = [math.exp(-beta_i * v / 2) for v in V]
        norm = math.sqrt(sum(t * t for t in a))
        a = [t / norm for t in a]
        for _ in range(5):
            mean = sum(a) / n
            a = [2 * mean - t for t in a]
            a = [max(t, 0.0) for t in a]
            norm = math.sqrt(sum(t * t for t in a))
            a = [t / norm for t in a]
        rho_acc = [r + t * t for r, t in zip(rho_acc, a)]
    total = sum(rho_acc)
    return [r / total for r in rho_acc]


@pytest.mark.parametrize("seed", range(5))
def test_matches_literal_transcription(seed):
    rng = np.random.default_rng(seed)
    V = rng.uniform(-3, 3, size=64)
    beta = float(rng.uniform(0.5, 4))
    expected = literal_algorithm_1(V.tolist(), beta)
    np.testing.assert_allclose(annealed_qae(V, beta), expected, rtol=1e-10, atol=1e-14)


def test_shift_invariance_avoids_overflow():
    V = np.linspace(-2000.0, 0.0, 32)  # exp(-beta V / 2) overflows without the shift by min V
    masses = annealed_qae(V, 1.0)
    assert np.isfinite(masses).all() and masses.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(annealed_qae(V + 1e3, 1.0), masses, rtol=1e-9, atol=1e-15)


def test_paper_defaults_far_from_exact():
    """Measured at paper defaults (PAPER_POTENTIAL, D=0.3, domain (-3, 3), n=7, beta=1/D):
    TV = 0.967, KL(annealed || exact) = 25.5 nats, KL(exact || annealed) = inf (annealed is zero on
    12 grid points where exact > 0).  Inversion about the mean with clipping moves mass *away* from
    the wells: 54 % of the annealed mass lies at |x| > 2.2, where the exact mass is 1.9e-8.
    """
    problem = FPProblem.paper()
    result = run_annealed(problem)
    exact = problem.masses_exact
    assert result.grover_iterations == 30 and result.potential_evaluations == 128
    assert result.masses.sum() == pytest.approx(1.0, abs=1e-12)
    assert total_variation(result.masses, exact) > 0.9
    assert kl_divergence(result.masses, exact) > 20
    assert kl_divergence(exact, result.masses) == math.inf
    tails = np.abs(problem.axis) > 2.2
    assert result.masses[tails].sum() > 0.5 and exact[tails].sum() < 1e-6


def test_density_and_beta_convention():
    problem = FPProblem.paper()
    np.testing.assert_array_equal(run_annealed(problem).masses, annealed_qae(problem.values, 1 / 0.3))
    assert problem.h * annealed_density(problem).sum() == pytest.approx(1.0, abs=1e-12)


def test_knob_study_rows():
    problem = FPProblem.paper(num_index_qubits=5)
    rows = annealed_knob_study(problem, n_grover_values=[0, 5], n_anneal_values=[1, 6])
    assert [(r["n_anneal"], r["n_grover"]) for r in rows] == [(1, 0), (1, 5), (6, 0), (6, 5)]
    for r in rows:
        assert 0 <= r["tv"] <= 1 and r["mse"] >= 0
    assert rows[2]["tv"] < rows[3]["tv"]  # without the inner loop the schedule alone is closer


def test_bad_knobs():
    with pytest.raises(ValueError, match="n_anneal .* got 0"):
        annealed_qae(np.zeros(4), 1.0, n_anneal=0)
    with pytest.raises(ValueError, match="beta_start_fraction .* got 0"):
        annealed_qae(np.zeros(4), 1.0, beta_start_fraction=0)
    with pytest.raises(ValueError, match="beta .* got -1"):
        annealed_qae(np.zeros(4), -1.0)
    with pytest.raises(ValueError, match="finite 1-D"):
        annealed_qae(np.array([0.0, np.nan]), 1.0)


def test_divergences():
    p = np.array([0.5, 0.5, 0.0])
    q = np.array([0.25, 0.25, 0.5])
    assert total_variation(p, p) == 0.0
    assert total_variation(p, q) == pytest.approx(0.5)
    assert total_variation([1.0, 0.0], [0.0, 1.0]) == 1.0
    assert kl_divergence(p, q) == pytest.approx(math.log(2))  # 0 log 0 = 0
    assert kl_divergence(q, p) == math.inf
    assert mse(p, q) == pytest.approx((0.0625 * 2 + 0.25) / 3)
    with pytest.raises(ValueError, match="sum to 1"):
        total_variation([0.5, 0.4], [0.5, 0.5])
    with pytest.raises(ValueError, match="equal length"):
        kl_divergence([1.0], [0.5, 0.5])


def test_kl_inf_of_the_paper_setting_is_a_rounding_outcome_of_the_shift():
    """The V - min V shift changes only rounding: exact zeros in the wells with it, ~1e-34 residues
    and KL(exact || Alg. 1) of tens of nats without it (55.0 on one CPU, 54.0 on another: numpy's exp
    dispatches to different SIMD code, and the residues are its last bits); TV and the reverse KL are
    the same."""
    p = FPProblem.paper()
    shifted = annealed_qae(p.values, 1 / p.D)
    literal = annealed_qae(p.values, 1 / p.D, shift=False)
    exact = p.masses_exact
    assert kl_divergence(exact, shifted) == np.inf
    zeros = shifted == 0
    assert zeros.any() and np.all((literal[zeros] > 0) & (literal[zeros] < 1e-30))
    assert exact[zeros].sum() > 0.5  # the wells: most of rho*'s mass
    assert 40 < kl_divergence(exact, literal) < 70
    assert total_variation(shifted, exact) == pytest.approx(total_variation(literal, exact), abs=1e-12)
    assert kl_divergence(shifted, exact) == pytest.approx(kl_divergence(literal, exact), rel=1e-9)
    with pytest.raises(ValueError, match="overflows"):
        annealed_qae(np.array([-1e4, 0.0]), 1.0, shift=False)
