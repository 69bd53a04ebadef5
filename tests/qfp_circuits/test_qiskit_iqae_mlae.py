"""IQAE and MLAE (qfp_circuits/estimators/iterative.py, mlae.py) against qiskit-algorithms'
IterativeAmplitudeEstimation and MaximumLikelihoodAmplitudeEstimation (test-only references), on the
same shots: a stand-in sampler hands qiskit the counts our run drew, circuit by circuit. qiskit's IAE
has no no-overshooting rule (Grinko et al. Algorithm 1 cuts the shots of the deepest rounds; ours
does), so the IQAE comparison takes the runs where that rule did not act."""

import math

import numpy as np
import pytest
from scipy.optimize import fmin

pytest.importorskip("qiskit_algorithms")

from qiskit import QuantumCircuit  # noqa: E402
from qiskit_algorithms import (  # noqa: E402
    EstimationProblem,
    IterativeAmplitudeEstimation,
    MaximumLikelihoodAmplitudeEstimation,
)

from qfp_circuits.estimators import IterativeQAE, MaximumLikelihoodQAE  # noqa: E402
from qfp_circuits.estimators.bernoulli import BernoulliProblem  # noqa: E402
from qfp_circuits.estimators.engines import AnalyticEngine  # noqa: E402
from qfp_circuits.estimators.likelihood import log_likelihood  # noqa: E402


class _Counts:
    def __init__(self, ones, shots):
        self.ones, self.shots = ones, shots

    def get_counts(self):
        return {"1": self.ones, "0": self.shots - self.ones}


class _Data:
    def __init__(self, counts):
        self._counts = counts

    def keys(self):
        return ["c"]

    def __getattr__(self, name):
        return self.__dict__["_counts"]


class _PubResult:
    def __init__(self, ones, shots):
        self.data, self.metadata = _Data(_Counts(ones, shots)), {"shots": shots}


class ReplaySampler:
    """A qiskit sampler that returns recorded (ones, shots), one per circuit, in order."""

    def __init__(self, records, default_shots):
        self.records, self.default_shots = list(records), default_shots

    def run(self, pubs):
        out = [_PubResult(*self.records.pop(0)) for _ in pubs]

        class Job:
            def result(self):
                return out

        return Job()


def _problem(a):
    qc = QuantumCircuit(1)
    qc.ry(2 * math.asin(math.sqrt(a)), 0)
    return EstimationProblem(qc, objective_qubits=[0])


SLOW = pytest.mark.slow


@pytest.mark.parametrize("a", [pytest.param(0.02, marks=SLOW), 0.27, pytest.param(0.5, marks=SLOW),
                               pytest.param(0.93, marks=SLOW)])
def test_iqae_same_as_qiskit_on_the_same_shots(a):
    compared = 0
    est = IterativeQAE(0.01, alpha=0.05, shots=100, engine=AnalyticEngine())
    for seed in range(30):
        ours = est.estimate(BernoulliProblem(a), seed)
        d = ours.details
        if set(d["shots_per_round"]) != {100}:
            continue  # the no-overshooting rule cut a round's shots: qiskit has no such rule
        sampler = ReplaySampler(zip(d["ones_per_round"], d["shots_per_round"]), 100)
        ref = IterativeAmplitudeEstimation(0.01, 0.05, sampler=sampler).estimate(_problem(a))
        assert tuple(ref.powers[1:]) == d["powers"]
        assert ours.confidence_interval == pytest.approx(ref.confidence_interval, abs=1e-12)
        assert ours.estimate == pytest.approx(ref.estimation, abs=1e-12)
        assert ours.cost.grover_applications == ref.num_oracle_queries  # qiskit counts N_Q
        compared += 1
    assert compared >= 3


def qiskit_grid_points(powers) -> int:
    """The grid of qiskit-algorithms' default MLAE minimiser: max(10^4, pi/2 10^3 2 max power) points."""
    return max(10000, int(math.pi / 2 * 1000 * 2 * powers[-1]))


def grid_then_fmin(points: int):
    """qiskit-algorithms' default MLAE minimiser (scipy.optimize.brute: its objective on ``points`` points
    of np.mgrid over the bounds, then fmin from the best) with the grid evaluated in one call of the
    objective (qiskit's log-likelihood takes arrays) instead of one call per point: ~100x faster at
    m = 6 (50,265 points), and the same minimum (test_the_one_call_grid_is_qiskits_default_minimiser)."""

    def minimise(objective, bounds):
        ((low, high),) = bounds
        grid = np.mgrid[low:high:complex(points)]
        return float(fmin(objective, grid[np.argmin(objective(grid))], disp=False)[0])

    return minimise


def _qiskit_mlae(powers, ones, minimizer=None):
    sampler = ReplaySampler([(h, 100) for h in ones], 100)
    return MaximumLikelihoodAmplitudeEstimation(list(powers), minimizer=minimizer, sampler=sampler)


@pytest.mark.slow
def test_the_one_call_grid_is_qiskits_default_minimiser():
    est = MaximumLikelihoodQAE(6, shots=100, engine=AnalyticEngine())
    ones = est.estimate(BernoulliProblem(0.27), 0).details["ones"]
    default = _qiskit_mlae(est.powers, ones).estimate(_problem(0.27))
    minimiser = grid_then_fmin(qiskit_grid_points(est.powers))
    fast = _qiskit_mlae(est.powers, ones, minimiser).estimate(_problem(0.27))
    assert fast.theta == default.theta and fast.estimation == default.estimation


@pytest.mark.parametrize("a", [0.02, 0.27, 0.5, 0.93])
@pytest.mark.parametrize("m", [3, 6])
@pytest.mark.slow
def test_mlae_same_as_qiskit_on_the_same_shots(a, m):
    est = MaximumLikelihoodQAE(m, shots=100, engine=AnalyticEngine())
    minimiser = grid_then_fmin(qiskit_grid_points(est.powers))  # qiskit's default, one call per grid
    for seed in range(3):
        ours = est.estimate(BernoulliProblem(a), seed)
        ref = _qiskit_mlae(est.powers, ours.details["ones"], minimiser).estimate(_problem(a))
        # qiskit's default maximiser is scipy's brute grid finished by fmin (xtol 1e-4): the same
        # maximum to within that tolerance, and ours never at a lower likelihood
        theta, ones, shots = ours.details["theta"], ours.details["ones"], [100] * len(est.powers)
        assert theta == pytest.approx(ref.theta, abs=1e-4)
        assert log_likelihood(theta, est.powers, ones, shots) >= log_likelihood(ref.theta, est.powers, ones,
                                                                                shots) - 1e-9
        assert ours.cost.grover_applications == ref.num_oracle_queries
