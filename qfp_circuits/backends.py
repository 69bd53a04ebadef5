"""Backends for the agent: "give me rho* on the grid for this potential", selectable by name.

Every backend takes an :class:`~qfp_circuits.physics.problem.FPProblem` and a seed and returns a
:class:`DensityEstimate` (the density on the grid and the queries spent). Backends are objects
passed to whoever needs them (no global setting):

* ``circuit``  - canonical QAE simulated on our statevector simulator; Corollary 1 (cor:rhostar):
  rho*(x_i) = exp(-V_i/D) / Z_N-hat with Z_N-hat = N M h^d a-hat (eq. good_amplitude);
* ``analytic`` - the same QAE statistics drawn from the closed-form outcome distribution (no circuit);
* ``annealed`` - the paper's Algorithm 1 (alg:qae), a classical loop;
* ``exact``    - the exact discrete Boltzmann density exp(-V_i/D)/Z_N.

Corollary 1 for the agent: an error in Z_N-hat multiplies rho*-hat by a constant, so it only shifts
log rho*-hat, and the bonus alpha log(1/rho*-hat(s)), by the same constant at every state: the
bonus's differences between states are those of the exact rho*. ``circuit``/``analytic`` therefore
change the agent only through a state-independent offset; ``annealed`` changes the shape.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from qfp_circuits.estimators.canonical import CanonicalQAE
from qfp_circuits.estimators.engines import make_engine
from qfp_circuits.estimators.results import Cost
from qfp_circuits.physics.annealed import run_annealed
from qfp_circuits.physics.problem import FPProblem, exp_or_none

__all__ = ["DensityEstimate", "DensityBackend", "CircuitBackend", "AnalyticBackend", "AnnealedBackend",
           "ExactBackend", "BACKENDS", "make_backend"]


@dataclass(frozen=True)
class DensityEstimate:
    """rho*-hat on the problem's grid (integrates to ~1 with weight h^d) and what it cost."""

    rho: np.ndarray
    Z_estimate: float | None
    """Z_N-hat, or None when the backend gives none or it is outside float64's range."""
    cost: Cost
    backend: str


@runtime_checkable
class DensityBackend(Protocol):
    name: str

    def density(self, problem: FPProblem, seed) -> DensityEstimate: ...


def _problem_key(problem: FPProblem) -> bytes:
    return hashlib.sha1(problem.p.tobytes()).digest()


class _QAEBackend:
    """Shared by ``circuit`` and ``analytic``: canonical QAE with m evaluation qubits and K shots."""

    name = "circuit"
    """Also the name of the execution engine (qfp_circuits.estimators.engines.ENGINES) it runs on."""

    def __init__(self, eval_qubits: int = 8, shots: int = 16, refine: str = "mle"):
        self.eval_qubits, self.shots, self.refine = eval_qubits, shots, refine
        self._estimator = CanonicalQAE(eval_qubits, shots=shots, refine=refine, engine=make_engine(self.name))
        self._cache: dict[bytes, tuple] = {}

    def density(self, problem: FPProblem, seed) -> DensityEstimate:
        # The outcome distribution of the same circuit is the same: simulate once per distinct oracle
        # (keyed by its p_i), draw fresh shots every call.
        key = _problem_key(problem)
        if key not in self._cache:
            if len(self._cache) > 64:
                self._cache.clear()
            self._cache[key] = self._estimator.distribution(problem)
        res = self._estimator.estimate_from_distribution(problem, *self._cache[key], seed=seed)
        log_z = problem.log_Z_from_amplitude(res.estimate) if res.estimate > 0 else np.inf
        rho = np.exp(problem.log_weights - log_z)
        return DensityEstimate(rho, res.Z_estimate if res.estimate > 0 else None, res.cost, self.name)


class CircuitBackend(_QAEBackend):
    name = "circuit"


class AnalyticBackend(_QAEBackend):
    name = "analytic"


class AnnealedBackend:
    """Algorithm 1 exactly as written; rho-hat = masses / h^d."""

    name = "annealed"

    def __init__(self, n_anneal: int = 6, n_grover: int = 5, beta_start_fraction: float = 0.3):
        self.n_anneal, self.n_grover, self.beta_start_fraction = n_anneal, n_grover, beta_start_fraction

    def density(self, problem: FPProblem, seed=None) -> DensityEstimate:
        res = run_annealed(problem, n_anneal=self.n_anneal, n_grover=self.n_grover,
                           beta_start_fraction=self.beta_start_fraction)
        cost = Cost(oracle_queries=0, grover_applications=res.grover_iterations, shots=0,
                    potential_evaluations=res.potential_evaluations)
        return DensityEstimate(res.masses / problem.h ** problem.dim, None, cost, self.name)


class ExactBackend:
    """The exact discrete density exp(-V_i/D)/Z_N (every V_i evaluated)."""

    name = "exact"

    def density(self, problem: FPProblem, seed=None) -> DensityEstimate:
        cost = Cost(oracle_queries=0, grover_applications=0, shots=0, potential_evaluations=problem.N)
        return DensityEstimate(problem.rho_exact, exp_or_none(problem.log_Z_exact)[0], cost, self.name)


BACKENDS = {"circuit": CircuitBackend, "analytic": AnalyticBackend, "annealed": AnnealedBackend,
            "exact": ExactBackend}


def make_backend(name: str, **knobs) -> DensityBackend:
    """A backend by name; ``knobs`` go to its constructor (eval_qubits, shots, refine for QAE ones)."""
    if name not in BACKENDS:
        raise ValueError(f"unknown backend {name!r}; choose one of {sorted(BACKENDS)}")
    return BACKENDS[name](**knobs)
