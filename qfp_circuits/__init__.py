"""QuantFPFlow circuits package: problem, estimators, closed forms and the paper's Algorithm 1.

Conventions, stated once: qubit order is little-endian (qubit 0 is the least significant bit of a
basis index); grid flat index ``i = sum_k i_k * N1**k`` (dimension 0 least significant); the grid
is ``linspace(a, b, 2**n)`` per dimension (Algorithm 1, line 1).
"""

from qfp_circuits.estimators.classical import ExactSum, MonteCarlo, Quadrature, QuasiMonteCarlo
from qfp_circuits.estimators.results import AmplitudeResult, Cost
from qfp_circuits.physics.annealed import (
    AnnealedResult,
    annealed_density,
    annealed_knob_study,
    annealed_qae,
    run_annealed,
)
from qfp_circuits.physics.divergence import kl_divergence, mse, total_variation
from qfp_circuits.physics.expr import Potential, parse_potential, validate_expression
from qfp_circuits.physics.problem import (
    PAPER_D,
    PAPER_DOMAIN,
    PAPER_NUM_INDEX_QUBITS,
    PAPER_POTENTIAL,
    FPProblem,
)
from qfp_circuits.rng import as_generator
from qfp_circuits.theory import (
    bhmt_error_bound,
    estimate_distribution,
    fejer_kernel,
    grid_estimate,
    heisenberg_limit,
    mc_standard_error,
    mle_canonical,
    qae_outcome_distribution,
    success_probability_lower_bound,
    theta_from_amplitude,
)

__all__ = [
    "AmplitudeResult",
    "AnnealedResult",
    "Cost",
    "ExactSum",
    "FPProblem",
    "MonteCarlo",
    "PAPER_D",
    "PAPER_DOMAIN",
    "PAPER_NUM_INDEX_QUBITS",
    "PAPER_POTENTIAL",
    "Potential",
    "Quadrature",
    "QuasiMonteCarlo",
    "annealed_density",
    "annealed_knob_study",
    "annealed_qae",
    "as_generator",
    "bhmt_error_bound",
    "estimate_distribution",
    "fejer_kernel",
    "grid_estimate",
    "heisenberg_limit",
    "kl_divergence",
    "mc_standard_error",
    "mle_canonical",
    "mse",
    "parse_potential",
    "qae_outcome_distribution",
    "run_annealed",
    "success_probability_lower_bound",
    "theta_from_amplitude",
    "total_variation",
    "validate_expression",
]
