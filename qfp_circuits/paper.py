"""The paper's constants, in one place: every module that needs one imports it from here.

The potential of the Fokker-Planck experiment (Section 5.4) is written once, as the expression
:data:`POTENTIAL`; :func:`potential` and :func:`potential_derivative` are its closed forms on arrays
(tests/qfp_circuits/test_paper.py checks them against the parsed expression and against a finite
difference, so the three cannot drift apart).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "BETA", "D", "DOMAIN", "EPISODES", "FINAL_EPISODES", "HORIZON", "NUM_INDEX_QUBITS", "POTENTIAL",
    "TABLE1", "TABLE1_COLUMNS", "potential", "potential_derivative",
]

POTENTIAL = "0.5*(x**2-2)**2 + 0.3*sin(3*x)"
"""V(x) of the paper's Fokker--Planck experiment (Section 5.4), as a qfp_circuits expression."""
D = 0.3
"""Diffusion D (hyperparameter table)."""
BETA = 1.5
"""FP inverse temperature beta of QAE(V_FP, beta) in Algorithm 2 (hyperparameter table)."""
NUM_INDEX_QUBITS = 7
"""QAE qubits n (hyperparameter table): a grid of 2^7 = 128 points."""
DOMAIN = (-3.0, 3.0)
"""Our choice: the paper does not state the range [a, b] of Algorithm 1."""
HORIZON = 200
"""Episode horizon H (hyperparameter table)."""
EPISODES = 400
"""Training episodes per agent (Section "Baselines")."""
FINAL_EPISODES = 80
"""Table 1 averages over the final 80 episodes (fewer where a run has fewer)."""

TABLE1_COLUMNS = ("mean_return", "std_return", "peak", "global_rate", "sample_efficiency")
"""The columns of Table 1 (tab:results), in its order."""
TABLE1 = {
    "QuantFPFlow": (1295.7, 423.2, 2235.5, 0.339, 5.877),
    "SAC": (1284.0, 474.0, 2378.5, 0.307, 6.576),
    "DDPG": (628.4, 1005.5, 2274.5, 0.223, 5.969),
    "Random": (-670.4, 73.6, -355.2, 0.001, -3.319),
}
"""The paper's Table 1: method -> values in the order of :data:`TABLE1_COLUMNS`."""


def potential(x) -> np.ndarray:
    """V(x) = 0.5 (x^2 - 2)^2 + 0.3 sin(3x), elementwise (:data:`POTENTIAL` in closed form)."""
    x = np.asarray(x)
    return 0.5 * (x ** 2 - 2) ** 2 + 0.3 * np.sin(3 * x)


def potential_derivative(x) -> np.ndarray:
    """V'(x) = 2x (x^2 - 2) + 0.9 cos(3x), elementwise (the FP drift is -V')."""
    return 2 * x * (x * x - 2) + 0.9 * np.cos(3 * x)
