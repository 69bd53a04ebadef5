"""Amplitude estimators: canonical, iterative and maximum-likelihood QAE, and the classical references.

Each has ``estimate(problem, seed) -> AmplitudeResult`` whose cost is counted from what was run.
"""

from qfp_circuits.estimators.canonical import CanonicalQAE
from qfp_circuits.estimators.classical import ExactSum, MonteCarlo, Quadrature, QuasiMonteCarlo
from qfp_circuits.estimators.iterative import IterativeQAE
from qfp_circuits.estimators.mlae import MaximumLikelihoodQAE, NoiseAwareMLAE

__all__ = ["CanonicalQAE", "IterativeQAE", "MaximumLikelihoodQAE", "NoiseAwareMLAE", "MonteCarlo",
           "QuasiMonteCarlo",
           "Quadrature", "ExactSum"]
