"""QuantFPFlow (Algorithm 2): the agent (:mod:`agent.quantfpflow.agent`) and its config
(:mod:`agent.quantfpflow.config`)."""

from agent.quantfpflow.agent import QuantFPFlow, actor_gradient, fp_consistency_step, fp_potential, fp_problem
from agent.quantfpflow.config import BACKEND_NAMES, BONUS_AT, FP_POTENTIALS, VARIANTS, QuantFPFlowConfig

__all__ = ["BACKEND_NAMES", "BONUS_AT", "FP_POTENTIALS", "QuantFPFlow", "QuantFPFlowConfig", "VARIANTS",
           "actor_gradient", "fp_consistency_step", "fp_potential", "fp_problem"]
